# fivebar-plannerd (fivebar-plannerd --help lists every key: the long options). Installed as
# SYSCONFDIR/fivebar/plannerd.yaml, read by its systemd unit; a reinstall keeps an edited copy.
domain: 0
robot: [dextar, rp5ah]
workers: 2
# Requests waiting beyond the busy workers; more are answered PLAN_BUSY.
queue: 16
# Memory of the replies kept for clients that ask again [MB].
reply-cache-mb: 64
