# Many machines (issue 18, item 4): experiments/sharding/parallel-ssh.sh fits shards through GNU
# parallel over ssh, for real: an sshd of this test's own (keys made here, 127.0.0.1, a free port)
# is reached as two hosts, each shard is copied there (--transferfile), fitted, its DMP file copied
# back (--return) and removed there (--cleanup); the merged file equals one process's fit of all
# demos. Without an sshd that starts, the test fails. Also the Slurm job array's scripts: bash -n,
# and each task run here as Slurm would (SLURM_ARRAY_TASK_ID), then the merge, to the same file.
source "$CDMP_SOURCE_DIR/tests/cli/lib.sh"

for tool in /usr/sbin/sshd ssh ssh-keygen parallel rsync jq python3; do
  command -v "$tool" >/dev/null 2>&1 ||
    fail "$tool is not installed (Debian: openssh-server, openssh-client, parallel, rsync, jq)"
done
exp=$CDMP_SOURCE_DIR/experiments/sharding

# The database as 4 shard files of 3 demos and one process's fit of their union (the Makefile's).
make -s -C "$exp" BIN="$CDMP_BIN" OUT="$CDMP_TMP/make" SHARDS=4 PER_SHARD=3 \
  "$CDMP_TMP/make/single/dmps.json" >make.log 2>&1 || { cat make.log >&2; fail "make of the shards"; }
mkdir -p shards
cp "$CDMP_TMP"/make/shards/shard-[0-3].csv shards/
flags=(-N 20 --no-provenance)  # the Makefile's FIT_FLAGS at BASIS=20

# The sshd: host and user keys, its config, the client's config naming two hosts.
ssh_dir=$CDMP_TMP/ssh
mkdir -p "$ssh_dir/home" && chmod 700 "$ssh_dir"
ssh-keygen -q -t ed25519 -N '' -f "$ssh_dir/host_key"
ssh-keygen -q -t ed25519 -N '' -f "$ssh_dir/user_key"
cp "$ssh_dir/user_key.pub" "$ssh_dir/authorized_keys"
port=$(python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
cat >"$ssh_dir/sshd_config" <<EOF
ListenAddress 127.0.0.1
Port $port
HostKey $ssh_dir/host_key
PidFile $ssh_dir/sshd.pid
AuthorizedKeysFile $ssh_dir/authorized_keys
StrictModes no
UsePAM no
PubkeyAuthentication yes
PasswordAuthentication no
KbdInteractiveAuthentication no
PermitRootLogin prohibit-password
LogLevel VERBOSE
SetEnv HOME=$ssh_dir/home
EOF
# Run by root (CI in a container), sshd's privilege separation needs its empty folder.
if [ "$(id -u)" -eq 0 ] && [ ! -d /run/sshd ]; then
  mkdir -p /run/sshd && chmod 755 /run/sshd
fi
/usr/sbin/sshd -t -f "$ssh_dir/sshd_config" 2>sshd-check.err ||
  { cat sshd-check.err >&2; fail "sshd does not accept the test's configuration"; }
/usr/sbin/sshd -D -e -f "$ssh_dir/sshd_config" 2>"$ssh_dir/sshd.log" &
sshd_pid=$!
trap 'kill "$sshd_pid" 2>/dev/null || true' EXIT

echo "[127.0.0.1]:$port $(cut -d' ' -f1,2 "$ssh_dir/host_key.pub")" >"$ssh_dir/known_hosts"
cat >"$ssh_dir/ssh_config" <<EOF
Host host-a host-b
  HostName 127.0.0.1
  Port $port
  User $(id -un)
  IdentityFile $ssh_dir/user_key
  IdentitiesOnly yes
  UserKnownHostsFile $ssh_dir/known_hosts
  StrictHostKeyChecking yes
  BatchMode yes
  ConnectTimeout 5
  LogLevel ERROR
EOF
ssh_cmd="ssh -F $ssh_dir/ssh_config"
up=0
for _ in $(seq 50); do
  kill -0 "$sshd_pid" 2>/dev/null || { cat "$ssh_dir/sshd.log" >&2; fail "sshd did not start"; }
  if $ssh_cmd host-a true 2>ssh.err; then up=1; break; fi
  sleep 0.2
done
[ "$up" -eq 1 ] || { cat ssh.err "$ssh_dir/sshd.log" >&2; fail "no ssh login to the test's sshd on 127.0.0.1:$port within 10 s"; }

# Two hosts, one slot each (the same sshd under two names: two sshlogins to GNU parallel).
printf '1/host-a\n1/host-b\n' >hosts.txt
remote_dir=$CDMP_TMP/remote
mkdir -p "$remote_dir"
bash "$exp/parallel-ssh.sh" --sshloginfile hosts.txt --ssh "$ssh_cmd" --workdir "$remote_dir" \
  --cdmp-fit "$CDMP_BIN/cdmp-fit" --joblog jobs.log -o merged.json shards/shard-{0,1,2,3}.csv \
  -- "${flags[@]}" >par.out 2>par.err || { cat par.out par.err >&2; fail "parallel-ssh.sh failed"; }

# The jobs ran on both hosts, through ssh logins, and left nothing on them.
hosts=$(awk -F'\t' 'NR > 1 { print $2 }' jobs.log | sort -u | tr '\n' ' ')
[ "$hosts" = "host-a host-b " ] || { cat jobs.log >&2; fail "the jobs ran on '$hosts', not on both hosts"; }
[ "$(awk -F'\t' 'NR > 1 && $7 == 0' jobs.log | wc -l)" -eq 4 ] || { cat jobs.log >&2; fail "not 4 fits that exited 0"; }
logins=$(grep -c 'Accepted publickey' "$ssh_dir/sshd.log" || true)
[ "$logins" -ge 2 ] || fail "sshd logged $logins logins"
# (--cleanup also removes the emptied working folder)
left=$(find "$ssh_dir/home" $([ -d "$remote_dir" ] && echo "$remote_dir") -type f | wc -l)
[ "$left" -eq 0 ] || { find "$remote_dir" -type f >&2; fail "--cleanup left $left files on the hosts"; }

# The merged file: the same DMPs in the same order as one process's fit, and byte-identical to the
# same merge of shards fitted here.
jq -S . merged.json >a.json && jq -S . "$CDMP_TMP/make/single/dmps.json" >b.json
cmp a.json b.json || fail "the merged DMPs differ from one process's fit"
cdmp-run merged.json --no-provenance -o merged-run.csv
cdmp-run "$CDMP_TMP/make/single/dmps.json" --no-provenance -o single-run.csv
cmp merged-run.csv single-run.csv || fail "the merged DMP file runs to other trajectories than one process's"
mkdir -p here
for k in 0 1 2 3; do cdmp-fit "shards/shard-$k.csv" "${flags[@]}" -o "here/shard-$k.json"; done
jq -s -f "$exp/merge-dmps.jq" here/shard-{0,1,2,3}.json >here.json
cmp merged.json here.json || fail "the merge over ssh differs from the same merge of local fits"

# A fit that fails on a host fails the recipe, with no merged file.
echo "demo,t,px" >shards/bad.csv
if bash "$exp/parallel-ssh.sh" --sshloginfile hosts.txt --ssh "$ssh_cmd" --workdir "$remote_dir" \
  --cdmp-fit "$CDMP_BIN/cdmp-fit" -o bad.json shards/shard-0.csv shards/bad.csv \
  -- "${flags[@]}" >bad.out 2>bad.err; then
  fail "parallel-ssh.sh succeeded with a shard that cannot be fitted"
fi
grep -q "failed on its host" bad.err || { cat bad.err >&2; fail "no message naming the failed fit"; }
[ ! -e bad.json ] || fail "a merged file was written although a fit failed"
# The Slurm job array: the scripts parse; each task run as Slurm runs it, then the merge, gives
# the same file as the ssh recipe.
slurm=$exp/slurm
for script in "$slurm"/*.sbatch "$slurm/submit.sh"; do
  bash -n "$script" || fail "bash -n $script"
done
printf 'shards/shard-%d.csv\n' 0 1 2 3 >list.txt
for k in 0 1 2 3; do
  SLURM_ARRAY_TASK_ID=$k CDMP_FIT=$CDMP_BIN/cdmp-fit bash "$slurm/fit-shard.sbatch" list.txt slurm-fit \
    "${flags[@]}" || fail "fit-shard.sbatch, task $k"
done
bash "$slurm/merge.sbatch" list.txt slurm-fit slurm.json || fail "merge.sbatch"
cmp slurm.json merged.json || fail "the Slurm tasks' merge differs from the ssh recipe's"
expect_status 2 bash "$slurm/fit-shard.sbatch" list.txt slurm-fit
grep -q "not a task of a job array" last.err || fail "fit-shard.sbatch outside an array: $(cat last.err)"
# submit.sh against a stand-in sbatch that records its arguments: an array of 4 tasks, then the
# merge depending on that array's id.
mkdir -p fake-bin
cat >fake-bin/sbatch <<'EOF'
#!/usr/bin/env bash
echo "$*" >>"$SBATCH_CALLS"
echo "$((4000 + $(wc -l <"$SBATCH_CALLS")));cluster"
EOF
chmod +x fake-bin/sbatch
SBATCH_CALLS=$PWD/sbatch.calls PATH=$PWD/fake-bin:$PATH bash "$slurm/submit.sh" list.txt fit out.json -N 20 \
  >submit.out || fail "submit.sh"
sed -n 1p sbatch.calls | grep -q -- "--parsable --array=0-3 $slurm/fit-shard.sbatch list.txt fit -N 20$" ||
  fail "submit.sh's array job: $(sed -n 1p sbatch.calls)"
sed -n 2p sbatch.calls | grep -q -- "--dependency=afterok:4001 .*merge.sbatch list.txt fit out.json$" ||
  fail "submit.sh's merge job: $(sed -n 2p sbatch.calls)"
grep -q "job array 4001 (4 tasks); merge: job 4002" submit.out || fail "submit.sh printed: $(cat submit.out)"
echo "sharding over ssh: ok ($logins logins on 127.0.0.1:$port)"
