#!/usr/bin/env bash
# The virtual lab's network (issue 20, docs/lab.md): four PCs as network namespaces, joined by a
# Linux bridge in a namespace of its own. Every link is made inside the lab's namespaces (the
# veth pairs are created in the switch namespace, one end sent straight into its PC), so nothing
# is created in, or sent from, the machine's own namespace.
#
#   lab_net.sh up PREFIX       make PREFIX-sw and PREFIX-pc1 .. PREFIX-pc4
#   lab_net.sh down PREFIX     kill every process left in them (by pid), delete them
#   lab_net.sh watch PREFIX    wait until standard input closes (its owner died or is done), then down
#   lab_net.sh session [PREFIX]  up, print how to use it, wait for Ctrl-C, down
#
# PREFIX is fblab-<pid> (the owner's pid) so that several labs can run at once. PC n has the
# address 10.231.0.n/24 on its interface lab0 (the one Cyclone DDS is given through
# FIVEBAR_DDS_INTERFACE) and a route for 239.0.0.0/8 (multicast discovery) on it.
set -euo pipefail

readonly PCS=(pc1 pc2 pc3 pc4)
readonly SUBNET=10.231.0
readonly PC_INTERFACE=lab0

usage() {
  echo "usage: $0 up|down|watch PREFIX, or $0 session [PREFIX] (PREFIX: fblab-<number>)" >&2
  exit 2
}

# Every namespace of the lab, the switch first.
namespaces() {
  echo "$prefix-sw"
  for pc in "${PCS[@]}"; do echo "$prefix-$pc"; done
}

exists() { ip netns list | awk '{print $1}' | grep -qx "$1"; }

# Kills the processes left in namespace $1 by pid (TERM, then KILL after 2 s), checks that none is
# left, and deletes the namespace.
remove_namespace() {
  local ns=$1 pids tries
  pids=$(ip netns pids "$ns" 2>/dev/null || true)
  if [ -n "$pids" ]; then
    # shellcheck disable=SC2086  # one pid a word
    kill -TERM $pids 2>/dev/null || true
    for tries in $(seq 20); do
      [ -z "$(ip netns pids "$ns" 2>/dev/null || true)" ] && break
      sleep 0.1
    done
    pids=$(ip netns pids "$ns" 2>/dev/null || true)
    # shellcheck disable=SC2086
    [ -n "$pids" ] && kill -KILL $pids 2>/dev/null || true
    for tries in $(seq 20); do
      [ -z "$(ip netns pids "$ns" 2>/dev/null || true)" ] && break
      sleep 0.1
    done
  fi
  pids=$(ip netns pids "$ns" 2>/dev/null || true)
  [ -z "$pids" ] || echo "lab_net: processes still in $ns: $pids" >&2
  ip netns del "$ns" 2>/dev/null || true
}

down() {
  local ns
  for ns in $(namespaces); do
    exists "$ns" && remove_namespace "$ns"
  done
  return 0
}

up() {
  down  # leftovers of an earlier owner with the same pid
  local sw="$prefix-sw" n=1 pc
  ip netns add "$sw"
  ip -n "$sw" link set lo up
  # No multicast snooping: without an IGMP querier in the lab, discovery would depend on it.
  ip -n "$sw" link add br0 type bridge mcast_snooping 0
  ip -n "$sw" link set br0 up
  for pc in "${PCS[@]}"; do
    local ns="$prefix-$pc"
    ip netns add "$ns"
    ip -n "$ns" link set lo up
    ip -n "$sw" link add "$pc" type veth peer name "$PC_INTERFACE" netns "$ns"
    ip -n "$sw" link set "$pc" master br0 up
    ip -n "$ns" addr add "$SUBNET.$n/24" dev "$PC_INTERFACE"
    ip -n "$ns" link set "$PC_INTERFACE" up
    ip -n "$ns" route add 239.0.0.0/8 dev "$PC_INTERFACE"
    n=$((n + 1))
  done
}

[ $# -ge 1 ] || usage
command=$1
prefix=${2:-fblab-$$}
[[ $prefix =~ ^fblab-[0-9]+$ ]] || usage
[ "$(id -u)" -eq 0 ] || { echo "lab_net: needs root (network namespaces)" >&2; exit 1; }

case $command in
  up)
    trap 'status=$?; [ $status -eq 0 ] || down; exit $status' EXIT
    up
    ;;
  down) down ;;
  watch)
    trap down EXIT
    trap 'exit 130' INT TERM
    while read -r _; do :; done
    ;;
  session)
    trap down EXIT
    trap 'exit 130' INT TERM
    up
    echo "lab $prefix is up: PCs ${PCS[*]/#/$prefix-}, 10.231.0.1-4 on $PC_INTERFACE."
    echo "  export CYCLONEDDS_URI=file://$(cd "$(dirname "$0")/../.." && pwd)/deploy/cyclonedds/lab.xml FIVEBAR_DDS_INTERFACE=$PC_INTERFACE"
    echo "  ip netns exec $prefix-pc1 build/bin/fivebar-envd &   # and so on; Ctrl-C removes the lab"
    while :; do sleep 3600 & wait $!; done  # wait: a signal ends it at once
    ;;
  *) usage ;;
esac
