# fivebar-logd (fivebar-logd --help lists every key: the long options). Installed as
# SYSCONFDIR/fivebar/logd.yaml, read by its systemd unit; a reinstall keeps an edited copy.
domain: 0
# One run file per start there (the unit's StateDirectory).
dir: /var/lib/fivebar/logs
# Start a new file past 1 GB or after 24 h.
split-size: 1000
split-duration: 86400
