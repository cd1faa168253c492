idle-spin-us: 100
default-timeout: 2.5
instance-id: "planner-a"
cache-dir: /tmp/cache
