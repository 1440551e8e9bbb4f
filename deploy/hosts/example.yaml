# A deployment: which host runs which role of a run (see docs/running.md, "Running on several
# machines"). `mrtmp run --deployment FILE` starts a run this way from one machine;
# `mrtmp deploy units FILE -o DIR` writes each host's systemd units instead.
domain: 0
# The Fast DDS discovery server (fast-discovery-server, Debian package fastdds-tools):
# every participant finds the others through it; no multicast.
discovery: {host: table, port: 11811}
# The world's scene (relative paths are taken from this file's directory).
scene: mrtmp://scenes/two_pandas_example.yaml
# Where things are on every host (these are the defaults).
paths:
  bin_dir: /usr/local/bin
  config_dir: /etc/mrtmp
  state_dir: /var/lib/mrtmp
# Options the units give each role, beside their own.
args:
  world: [--time-scale, "1"]
hosts:
  - name: table
    address: 192.168.10.1
    exec: ssh table        # how `mrtmp run --deployment` starts a command there
    roles: [world, allocator]
  - name: left
    address: 192.168.10.2
    exec: ssh left
    roles: [agent r1]
  - name: right
    address: 192.168.10.3
    exec: ssh right
    roles: [agent r2]
