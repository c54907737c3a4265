#!/usr/bin/env bash
# Proves the README's two commands on a fresh Debian 12: builds a minimal bookworm root with
# debootstrap, installs only git and make there, clones this repository at one commit and runs
# `make demo` then `make test` in it, exactly as the README says. Each step is timed and logged in
# full; a one-screen summary follows. Exit status: 0 when every step passed, 1 when one failed,
# 2 for a bad flag.
#
# Needs root on a Debian (or Debian-like) host: debootstrap, mount and chroot. It takes long: the
# project's build dependencies (about 1-2 GB of packages) are downloaded, and the whole C++ project is
# built and tested. Not meant for CI.
set -euo pipefail

usage() {
  cat <<'EOF'
Usage: scripts/fresh-debian-check.sh [options]

Builds a fresh Debian 12 (bookworm, minbase) root, installs git and make in it, clones this
repository and runs `make demo` and `make test` there, timing each step.

Options:
  --ref REF        commit, branch or tag of this repository to check (default: HEAD). Only committed
                   work is seen: the clone never reads the working tree.
  --root-dir DIR   where to build the root (must be empty or absent; kept afterwards). Default: a new
                   directory under /var/tmp, removed at the end unless --keep-root.
  --log-dir DIR    where the full logs go (default: /tmp/fresh-debian-logs)
  --mirror URL     Debian mirror (default: the host's bookworm mirror in /etc/apt/sources.list.d/*,
                   else http://deb.debian.org/debian)
  --keep-root      do not remove the root at the end (its mounts are still undone)
  -h, --help       this message
EOF
}

die_usage() {
  echo "fresh-debian-check: $*" >&2
  usage >&2
  exit 2
}

ref=HEAD
root_dir=""
log_dir=/tmp/fresh-debian-logs
mirror=""
keep_root=0
while (($# > 0)); do
  case $1 in
    --ref | --root-dir | --log-dir | --mirror)
      if (($# < 2)) || [[ -z $2 ]]; then die_usage "$1 needs a value"; fi
      case $1 in
        --ref) ref=$2 ;;
        --root-dir) root_dir=$2 ;;
        --log-dir) log_dir=$2 ;;
        --mirror) mirror=$2 ;;
      esac
      shift 2
      ;;
    --ref=* | --root-dir=* | --log-dir=* | --mirror=*)
      value=${1#*=}
      [[ -n $value ]] || die_usage "${1%%=*} needs a value"
      case $1 in
        --ref=*) ref=$value ;;
        --root-dir=*) root_dir=$value ;;
        --log-dir=*) log_dir=$value ;;
        --mirror=*) mirror=$value ;;
      esac
      shift
      ;;
    --keep-root)
      keep_root=1
      shift
      ;;
    -h | --help)
      usage
      exit 0
      ;;
    *) die_usage "unknown argument: $1" ;;
  esac
done

log() { printf '%s  %s\n' "$(date +%T)" "$*"; }
die() {
  echo "fresh-debian-check: $*" >&2
  exit 1
}

[[ $(id -u) -eq 0 ]] || die "must run as root (debootstrap, mount and chroot need it)"

# The repository this script lives in, and the commit to check (resolved now, so that the summary
# names it and a branch moving meanwhile changes nothing).
script_dir=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
repo=$(git -C "$script_dir" rev-parse --show-toplevel) || die "$script_dir is not inside a git repository"
commit=$(git -C "$repo" rev-parse --verify --quiet "${ref}^{commit}") || die_usage "--ref $ref: no such commit in $repo"

# The host's Debian mirrors: the first URI serving `bookworm` (and `bookworm-security`) in the
# deb822 files of /etc/apt/sources.list.d/ or in one-line sources lists.
host_uri_for_suite() {
  local suite=$1 f
  for f in /etc/apt/sources.list.d/*.sources; do
    [[ -r $f ]] || continue
    # One stanza per blank-line-separated paragraph; print its URIs when its Suites has $suite.
    awk -v suite="$suite" '
      function flush() { if (has && uris != "") { split(uris, u, " "); print u[1]; found = 1; exit } uris = ""; has = 0 }
      /^[[:space:]]*$/ { flush(); next }
      /^URIs:/ { sub(/^URIs:[[:space:]]*/, ""); uris = $0 }
      /^Suites:/ { n = split($0, s, /[[:space:]]+/); for (i = 2; i <= n; i++) if (s[i] == suite) has = 1 }
      END { if (!found) flush() }
    ' "$f"
  done
  for f in /etc/apt/sources.list /etc/apt/sources.list.d/*.list; do
    [[ -r $f ]] || continue
    awk -v suite="$suite" '
      $1 == "deb" { i = 2; if ($2 ~ /^\[/) { while (i <= NF && $i !~ /\]$/) i++; i++ } if ($(i + 1) == suite) print $i }
    ' "$f"
  done
}
if [[ -z $mirror ]]; then
  mirror=$(host_uri_for_suite bookworm | head -n 1)
  mirror=${mirror:-http://deb.debian.org/debian}
fi
security_mirror=$(host_uri_for_suite bookworm-security | head -n 1)
security_mirror=${security_mirror:-http://deb.debian.org/debian-security}

# The root. A directory we create is removed at the end; one given by --root-dir is kept.
remove_root=0
if [[ -z $root_dir ]]; then
  mkdir -p /var/tmp
  root_dir=$(cd "$(mktemp -d /var/tmp/fresh-debian.XXXXXX)" && pwd -P)
  # mktemp makes it 0700, and it becomes the root's "/": apt's _apt user (and any other) could not
  # reach a thing.
  chmod 755 "$root_dir"
  ((keep_root)) || remove_root=1
else
  if [[ -e $root_dir ]] && [[ -n $(ls -A "$root_dir") ]]; then
    die_usage "--root-dir $root_dir is not empty"
  fi
  mkdir -p "$root_dir"
  root_dir=$(cd "$root_dir" && pwd -P)
  chmod 755 "$root_dir"
fi
mkdir -p "$log_dir"
log_dir=$(cd "$log_dir" && pwd)
rm -f "$log_dir"/[0-9][0-9]-*.log "$log_dir"/summary.txt "$log_dir"/ctest-LastTest.log

# Mounts below the root, deepest first (from /proc/mounts, so that nothing is missed).
mounts_below_root() {
  awk -v r="$root_dir" '$2 == r || index($2, r "/") == 1 { print $2 }' /proc/mounts | sort -r
}

step_pid=""
cleanup() {
  local rc=$? pid m
  trap - EXIT INT TERM
  if [[ -n $step_pid ]] && kill -0 "$step_pid" 2>/dev/null; then kill "$step_pid" 2>/dev/null || true; fi
  # Whatever still runs inside the root (a test's server, a browser left behind) holds its mounts:
  # stop those processes, found by their root directory, so the mounts can go.
  for pid in /proc/[0-9]*; do
    if [[ $(readlink "$pid/root" 2>/dev/null) == "$root_dir" ]]; then kill -9 "${pid#/proc/}" 2>/dev/null || true; fi
  done
  while read -r m; do
    [[ -n $m ]] || continue
    umount "$m" 2>/dev/null || umount -l "$m" 2>/dev/null || echo "fresh-debian-check: could not unmount $m" >&2
  done < <(mounts_below_root)
  if ((remove_root)); then
    if [[ -n $(mounts_below_root) ]]; then
      # Never delete a tree with the host's /dev, /proc or /sys still mounted inside it.
      echo "fresh-debian-check: mounts remain below $root_dir; not removing it" >&2
    else
      rm -rf --one-file-system "$root_dir"
    fi
  elif [[ -d $root_dir ]]; then
    echo "fresh-debian-check: the root stays in $root_dir" >&2
  fi
  exit "$rc"
}
trap cleanup EXIT
trap 'exit 130' INT
trap 'exit 143' TERM

# The environment inside the root: what a login shell on a fresh machine has, plus what this host's
# network needs (below). Nothing else of the host's environment leaks in.
root_env=(PATH=/usr/local/sbin:/usr/local/bin:/usr/sbin:/usr/bin:/sbin:/bin HOME=/root LANG=C.UTF-8 TERM=dumb)
# This host reaches the npm registry (and maybe apt) only through a TLS-intercepting proxy. Node does
# not read the system CA store by default, so `npm ci` fails with SELF_SIGNED_CERT_IN_CHAIN unless
# NODE_EXTRA_CA_CERTS names a bundle holding the proxy's CA: pass it on as the host sets it.
if [[ -n ${NODE_EXTRA_CA_CERTS:-} ]]; then root_env+=("NODE_EXTRA_CA_CERTS=$NODE_EXTRA_CA_CERTS"); fi
# An explicit proxy, where the host has one, is needed inside just the same (apt, npm and git read these).
for v in http_proxy https_proxy HTTP_PROXY HTTPS_PROXY no_proxy NO_PROXY; do
  if [[ -n ${!v:-} ]]; then root_env+=("$v=${!v}"); fi
done

# Runs a bash command line inside the root, in that environment.
in_root() { chroot "$root_dir" /usr/bin/env -i "${root_env[@]}" /bin/bash -c "$1"; }

# Steps: each runs in the background with its output in its own log file, every line prefixed by the
# time since the step began ([m:ss]), which shows where a long step spent its time. run_step returns
# 0 and leaves the step's exit status in last_rc: called in an `if`, `||` or `&&` context, it would
# run the step with `set -e` ignored, so a failing command inside a step would not end it.
step_names=()
step_rcs=()
step_secs=()
step_logs=()
last_rc=0
fmt_secs() { printf '%d:%02d' $(($1 / 60)) $(($1 % 60)); }
stamp() {
  local line start now s
  printf -v start '%(%s)T' -1
  while IFS= read -r line || [[ -n $line ]]; do
    printf -v now '%(%s)T' -1
    s=$((now - start))
    printf '[%d:%02d] %s\n' $((s / 60)) $((s % 60)) "$line"
  done
}
run_step() {
  local name=$1 logfile rc=0 start secs
  shift
  logfile=$(printf '%s/%02d-%s.log' "$log_dir" $((${#step_names[@]} + 1)) "${name//[^A-Za-z0-9]/-}")
  log "$name ... (log: $logfile)"
  start=$(date +%s)
  { "$@" 2>&1 </dev/null | stamp >"$logfile"; } &
  step_pid=$!
  wait "$step_pid" || rc=$?
  step_pid=""
  secs=$(($(date +%s) - start))
  step_names+=("$name")
  step_rcs+=("$rc")
  step_secs+=("$secs")
  step_logs+=("$logfile")
  log "$name: exit $rc, $(fmt_secs "$secs")"
  last_rc=$rc
}

summary() {
  local i first_failed=-1 total=0
  for i in "${!step_names[@]}"; do
    total=$((total + step_secs[i]))
    if ((step_rcs[i] != 0 && first_failed < 0)); then first_failed=$i; fi
  done
  {
    echo
    echo "== fresh Debian 12 check of $repo"
    echo "   commit $commit ($(git -C "$repo" log -1 --format='%h %s' "$commit" | cut -c1-70))"
    echo "   mirror $mirror, root $root_dir, logs $log_dir"
    printf '   %-22s %6s %9s\n' step exit wall
    for i in "${!step_names[@]}"; do
      printf '   %-22s %6d %9s\n' "${step_names[i]}" "${step_rcs[i]}" "$(fmt_secs "${step_secs[i]}")"
    done
    printf '   %-22s %6s %9s\n' total "" "$(fmt_secs "$total")"
    if ((first_failed >= 0)); then
      echo "== FAILED: ${step_names[first_failed]} (exit ${step_rcs[first_failed]}); end of ${step_logs[first_failed]}:"
      tail -n 12 "${step_logs[first_failed]}" | cut -c1-160 | sed 's/^/   | /'
    else
      echo "== PASSED: every step exited 0"
    fi
  } | tee "$log_dir/summary.txt"
  ((first_failed < 0))
}
# After a failed preparation step: the summary, and stop.
fail() {
  summary || true
  exit 1
}

# --- 1. The root: plain debootstrap, minbase (essential packages and apt only).
do_debootstrap() {
  if ! command -v debootstrap >/dev/null 2>&1; then
    DEBIAN_FRONTEND=noninteractive apt-get install -y -q debootstrap ||
      { apt-get update -q && DEBIAN_FRONTEND=noninteractive apt-get install -y -q debootstrap; }
  fi
  local keyring=()
  if [[ -r /usr/share/keyrings/debian-archive-keyring.gpg ]]; then
    keyring=(--keyring=/usr/share/keyrings/debian-archive-keyring.gpg)
  fi
  debootstrap --variant=minbase "${keyring[@]}" bookworm "$root_dir" "$mirror"
}
log "checking $commit of $repo in $root_dir"
run_step debootstrap do_debootstrap
((last_rc == 0)) || fail

# --- 2. What a real machine has and a debootstrap root lacks (in this shell: the mounts must be
# known to the cleanup).
# The sources of a normal Debian 12 install: updates and security too (chromium, for one, is only
# kept current in bookworm-security).
cat >"$root_dir/etc/apt/sources.list" <<EOF
deb $mirror bookworm main
deb $mirror bookworm-updates main
deb $security_mirror bookworm-security main
EOF
# No daemon may start inside the root when apt installs a package that ships one.
printf '#!/bin/sh\nexit 101\n' >"$root_dir/usr/sbin/policy-rc.d"
chmod 755 "$root_dir/usr/sbin/policy-rc.d"
# Name resolution: the host's resolver; and localhost, which a minbase root has no /etc/hosts for.
cp -L --remove-destination /etc/resolv.conf "$root_dir/etc/resolv.conf"
if [[ ! -s $root_dir/etc/hosts ]]; then
  printf '127.0.0.1\tlocalhost\n::1\t\tlocalhost ip6-localhost ip6-loopback\n' >"$root_dir/etc/hosts"
fi
# The host's extra CAs (here: the TLS proxy's), installed the Debian way by update-ca-certificates
# in step 3, or npm (and git over https) fail with SELF_SIGNED_CERT_IN_CHAIN.
mkdir -p "$root_dir/usr/local/share/ca-certificates"
for crt in /usr/local/share/ca-certificates/*; do
  if [[ -e $crt ]]; then cp -a "$crt" "$root_dir/usr/local/share/ca-certificates/"; fi
done
# A build runs compilers and a headless browser: /proc, /sys, the devices, ptys and a shared memory
# tmpfs (chromium's renderers fail without a writable /dev/shm).
mount -t proc proc "$root_dir/proc"
mount -t sysfs sysfs "$root_dir/sys"
mount --bind /dev "$root_dir/dev"
mount --bind /dev/pts "$root_dir/dev/pts"
mount -t tmpfs -o mode=1777,nosuid,nodev shm "$root_dir/dev/shm"

# --- 3. The CA bundle, then git and make: all a user installs by hand before the README's commands.
do_certificates() {
  # ca-certificates provides update-ca-certificates; npm depends on it anyway, so installing it first
  # hides nothing that `make` would have to install.
  in_root 'apt-get update -q && DEBIAN_FRONTEND=noninteractive apt-get install -y -q --no-install-recommends ca-certificates && update-ca-certificates'
  # NODE_EXTRA_CA_CERTS names a host path; if the root has no file there, give it the host's.
  if [[ -n ${NODE_EXTRA_CA_CERTS:-} && ! -e $root_dir$NODE_EXTRA_CA_CERTS && -r $NODE_EXTRA_CA_CERTS ]]; then
    mkdir -p "$(dirname "$root_dir$NODE_EXTRA_CA_CERTS")"
    cp -L "$NODE_EXTRA_CA_CERTS" "$root_dir$NODE_EXTRA_CA_CERTS"
  fi
}
do_git_make() {
  in_root 'DEBIAN_FRONTEND=noninteractive apt-get install -y -q --no-install-recommends git make'
}
run_step "ca certificates" do_certificates
((last_rc == 0)) || fail
run_step "apt-get git make" do_git_make
((last_rc == 0)) || fail

# --- 4. The clone, from the host's repository mounted read-only (committed objects only), which is
# unmounted again before anything is built.
mkdir -p "$root_dir/mnt/source"
mount --bind "$repo" "$root_dir/mnt/source"
mount -o remount,bind,ro "$root_dir/mnt/source"
do_clone() {
  in_root "git clone -q --no-local --no-checkout /mnt/source /root/rovbench && cd /root/rovbench && git checkout -q --detach $commit && git log -1 --format='%H %s'"
}
run_step clone do_clone
umount "$root_dir/mnt/source"
((last_rc == 0)) || fail

# --- 5. The README's two commands, each run whatever the other did.
run_step "make demo" in_root 'cd /root/rovbench && make demo'
run_step "make test" in_root 'cd /root/rovbench && make test'
# CTest's own full log, for the failures `--output-on-failure` shortens.
cp "$root_dir/root/rovbench/build/release/Testing/Temporary/LastTest.log" "$log_dir/ctest-LastTest.log" 2>/dev/null || true

summary || exit 1
