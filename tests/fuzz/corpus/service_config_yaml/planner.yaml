domain: 3
robot: [dextar, deploy/robots/rp5ah.yaml]
workers: 2
log-level: debug
