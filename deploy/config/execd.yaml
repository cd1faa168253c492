# fivebar-execd, one robot per process (fivebar-execd --help lists every key: the long options).
# Installed as SYSCONFDIR/fivebar/execd.yaml, read by fivebar-execd.service; a second robot gets
# execd-NAME.yaml and fivebar-execd@NAME.service. A reinstall keeps an edited copy.
domain: 0
robot: dextar
# The 1 kHz loop: SCHED_FIFO priority and locked memory (the unit raises the limits for them).
rt-priority: 80
lock-memory: true
# Stop a motion when its tracking error passes this [rad] (5 deg).
max-tracking-error: 0.0873
