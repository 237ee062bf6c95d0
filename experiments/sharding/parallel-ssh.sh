#!/usr/bin/env bash
# Fit shard files on several hosts with GNU parallel over ssh, and merge the DMP files in the
# order of the shards given (merge-dmps.jq), as experiments/sharding/Makefile does on one machine.
#
# Usage: parallel-ssh.sh --sshloginfile FILE -o MERGED.json [options] SHARD... [-- FIT-OPTION...]
#   --sshloginfile FILE  GNU parallel's list of hosts, one sshlogin a line ([ncpus/][ssh command]
#                        [user@]host, e.g. "4/node1" or "2/ssh -p 2222 node2"); each job takes
#                        one slot of one host
#   -o FILE              the merged DMP file (written through a temporary file, then renamed)
#   --ssh CMD            the ssh command of every host (default ssh; GNU parallel's --ssh)
#   --workdir DIR        where each host works (default ..., a new folder under
#                        ~/.parallel/tmp/ of the remote login, removed afterwards)
#   --cdmp-fit CMD       cdmp-fit on the hosts (default: cdmp-fit, found on their PATH)
#   --joblog FILE        GNU parallel's job log (which host fitted which shard, exit statuses)
#   -- FIT-OPTION...     the rest goes to every cdmp-fit (e.g. -- -N 30 --no-provenance)
# Each SHARD is a path relative to the current folder: it is copied to the host (--transferfile),
# fitted there to SHARD-NAME.json, the DMP file copied back (--return) into the current folder,
# and both removed from the host (--cleanup). The hosts need cdmp-fit, rsync and perl (GNU
# parallel's transfers and wrapper); this machine needs GNU parallel, rsync and jq. Shard names
# must differ (they name the returned files) and the demo names be unique across shards (the
# merge refuses a name seen twice). Exit status: 0 merged, 1 a fit or the merge failed, 2 usage.
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
usage() { sed -n '5,17p' "$0" | sed 's/^# \{0,1\}//' >&2; exit 2; }
die() { echo "parallel-ssh.sh: error: $*" >&2; exit "${2:-2}"; }

logins="" output="" ssh_cmd=ssh workdir=... fit=cdmp-fit joblog=""
shards=() fit_options=()
while [ $# -gt 0 ]; do
  case $1 in
    --sshloginfile|-o|--ssh|--workdir|--cdmp-fit|--joblog)
      [ $# -ge 2 ] || usage
      case $1 in
        --sshloginfile) logins=$2 ;; -o) output=$2 ;; --ssh) ssh_cmd=$2 ;;
        --workdir) workdir=$2 ;; --cdmp-fit) fit=$2 ;; --joblog) joblog=$2 ;;
      esac
      shift ;;
    --) shift; fit_options=("$@"); break ;;
    -h|--help) usage ;;
    -*) die "unknown option '$1'" ;;
    *) shards+=("$1") ;;
  esac
  shift
done
[ -n "$logins" ] || die "--sshloginfile is required"
[ -r "$logins" ] || die "$logins: cannot read the sshlogin file"
[ -n "$output" ] || die "-o is required"
[ ${#shards[@]} -gt 0 ] || die "no shard files"
for shard in "${shards[@]}"; do
  case $shard in /*) die "$shard: give shards relative to the current folder (they keep that path on the hosts)" ;; esac
  [ -r "$shard" ] || die "$shard: cannot read the shard" 1
done
names=$(for shard in "${shards[@]}"; do basename "${shard%.*}"; done)
[ "$(sort <<<"$names" | uniq -d)" = "" ] || die "two shards have the same name: $(sort <<<"$names" | uniq -d | head -n 1)"
for tool in parallel rsync jq; do
  command -v "$tool" >/dev/null || die "$tool is not installed (Debian: apt-get install $tool)" 1
done

# The fit command as one string for the remote shell; each word quoted, {} is GNU parallel's.
remote="$(printf '%q' "$fit") {}"
for option in "${fit_options[@]}"; do remote+=" $(printf '%q' "$option")"; done
remote+=" -o {/.}.json"
extra=()
[ -z "$joblog" ] || extra=(--joblog "$joblog")
parallel --will-cite --halt now,fail=1 --sshloginfile "$logins" --ssh "$ssh_cmd" \
  --workdir "$workdir" --transferfile {} --return {/.}.json --cleanup "${extra[@]}" \
  "$remote" ::: "${shards[@]}" ||
  die "a shard's fit failed on its host (see the messages above)" 1

fitted=()
while IFS= read -r name; do
  [ -s "$name.json" ] || die "$name.json did not come back from its host" 1
  fitted+=("$name.json")
done <<<"$names"
jq -s -f "$here/merge-dmps.jq" "${fitted[@]}" >"$output.tmp" || { rm -f "$output.tmp"; die "the merge failed" 1; }
mv "$output.tmp" "$output"
