# fivebar-envd (fivebar-envd --help lists every key: the long options). Installed as
# SYSCONFDIR/fivebar/envd.yaml, read by its systemd unit; a reinstall keeps an edited copy.
domain: 0
robot: [dextar, rp5ah]
resolution-deg: 1
# Obstacle sets and versions survive restarts in $STATE_DIRECTORY/envd (/var/lib/fivebar/envd
# under systemd); state-dir: overrides it.
