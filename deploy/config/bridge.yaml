# fivebar-bridge (fivebar-bridge --help lists every key: the long options). Installed as
# SYSCONFDIR/fivebar/bridge.yaml, read by its systemd unit; a reinstall keeps an edited copy.
domain: 0
# Foxglove WebSocket: ws://HOST:8765. 127.0.0.1 serves this host only; 0.0.0.0 the lab network
# (clients can only watch: client publishing is off).
bind: 127.0.0.1
port: 8765
