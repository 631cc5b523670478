#!/bin/bash
# scripts/same_numbers.sh OLD NEW: a refactor changes no number. Runs the same short trainings
# ([JT], [T], [SS]), an eval and the four protocols with both ftquad binaries and compares
# their metrics, policy.pt files (tensors byte for byte; the stored config's keys, those only
# NEW has named apart) and result JSON (timings aside). Prints ALL EQUAL or DIFFERENT.
# Both binaries must step the same MuJoCo: on terrain 4.1.0 and 2.2.2 give other numbers
# from the first step, which says nothing about a refactor (docs/performance.md).
set -e
cd "$(dirname "$0")/.."
# The library each binary loads (libmujoco.so.2.2.2, libmujoco.so.4.1.0): binaries from
# before the version was recorded say it this way too.
mujoco_of() { ldd "$1" | sed -n 's/.*libmujoco\.so\.\([0-9.]*\) =>.*/\1/p'; }
V_OLD=$(mujoco_of "$1"); V_NEW=$(mujoco_of "$2")
if [ "$V_OLD" != "$V_NEW" ]; then
  echo "DIFFERENT MuJoCo: $1 runs $V_OLD, $2 runs $V_NEW; same_numbers compares two builds of one MuJoCo"
  exit 1
fi
echo "both binaries run MuJoCo $V_OLD"
# Its own folder, so that two comparisons (two worktrees) can run at once.
export SAME_DIR=$(mktemp -d /tmp/same_numbers.XXXXXX)
P=results/failure_jt_cnn/policy.pt
for tag in old new; do
  B=$1; [ $tag = new ] && B=$2
  D=$SAME_DIR/$tag; rm -rf $D; mkdir -p $D
  T="--envs 16 --threads 2 --set ppo.steps_per_env=16 --set train.progress=off --set train.eval.every=2 --set train.eval.episodes=2 --set train.eval.seconds=1"
  $B train $T --frames 1024 --run-dir $D/jt > /dev/null
  $B train $T --frames 768 --set train.method=teacher --run-dir $D/t > /dev/null
  $B train $T --frames 1024 --set train.method=ss --run-dir $D/ss > /dev/null
  $B eval --checkpoint $P --episodes 8 --seconds 3 --threads 2 --json $D/eval.json > /dev/null
  $B eval --checkpoint $P --protocol survival --instances 4 --threads 2 --json $D/survival.json > /dev/null
  $B eval --checkpoint $D/jt/checkpoints/$(ls $D/jt/checkpoints | tail -1) --protocol return --env failure --instances 2 --threads 2 --json $D/return.json > /dev/null
  $B eval --checkpoint $P --protocol multi --joints 2 --instances 2 --threads 2 --json $D/multi.json > /dev/null
  $B eval --checkpoint $P --protocol lock_modes --instances 2 --threads 2 --json $D/lock_modes.json > /dev/null
done
/usr/bin/python3 - <<'PY'
import json, os, pickletools, yaml, zipfile
S=os.environ["SAME_DIR"]
def metrics(p):
    out=[]
    for l in open(p):
        j=json.loads(l)
        for k in ["wall_s","fps","collect_s","env_s","act_s","update_s"]: j.pop(k,None)
        # Keys older binaries lack: a figure the old binary does not log is no number of it.
        for k in ["sim_faults","kl_first","kl_stopped","regularization"]: j.pop(k,None)
        if "check" in j: j["check"].pop("seconds",None)
        # A term an older binary lacks is no number while it is off (0) in both runs.
        if "reward_terms" in j: j["reward_terms"]={k:v for k,v in j["reward_terms"].items() if v!=0}
        out.append(j)
    return out
def result(p):
    j=json.load(open(p))
    for k in ["seconds","env_steps_per_s","wall_s","steps_per_s"]: j.pop(k,None)
    j.get("agent",{}).pop("checkpoint",None); j.pop("checkpoint",None)
    # The MuJoCo versions, checked equal above (a key older binaries lack).
    j.pop("mujoco",None); j.pop("trained_mujoco",None); j.get("agent",{}).pop("trained_mujoco",None)
    # Result version 2 writes the budget as frames; version 1 as text: compare as text.
    j.pop("version",None); a=j.get("agent",{})
    if isinstance(a.get("frames"),int):
        m=lambda x: "%gM" % (x/1e6)
        p2=a.pop("phase2_frames",0)
        a["frames"]="0" if a.get("method")=="standing" else m(a["frames"])+("+"+m(p2) if a.get("method")=="ss" else "")
    return j
# policy.pt: every entry of the archive byte for byte (the tensors among them), and in
# data.pkl every pickle op; the stored config (a YAML string there) must hold the old one's
# keys at the old one's values. Keys only the new binary has are set aside and named: a
# config key added with its neutral default is text in the file, not a number.
def archive(p):
    z=zipfile.ZipFile(p)
    # The module's declaration of the "mujoco" entry goes with it (see pickle_parts).
    return {n.split("/",1)[1]: z.read(n).replace(b"  mujoco : str\n", b"") if n.endswith("code/__torch__.py") else z.read(n)
            for n in z.namelist()}
# The "mujoco" entry (the version, checked equal above; older binaries write none) is set
# aside with its value, and the memo's indices with it (they count entries).
MEMO = {"BINPUT", "LONG_BINPUT", "BINGET", "LONG_BINGET", "PUT", "GET", "MEMOIZE"}
def pickle_parts(b):
    ops, configs, skip = [], [], 0
    for op, arg, _ in pickletools.genops(b):
        if skip: skip -= 1; continue
        if op.name == "BINUNICODE" and arg == "mujoco": skip = 3; continue  # its memo, its value, its memo
        if isinstance(arg, str) and "\n" in arg and ":" in arg: configs.append(yaml.safe_load(arg)); arg = "<config>"
        ops.append((op.name, None if op.name in MEMO else arg))
    return ops, configs
def without_added(old, new, path, added):
    if not (isinstance(old, dict) and isinstance(new, dict)): return new
    for k in new:
        if k not in old: added.append(path + k)
    return {k: without_added(old[k], v, path + k + ".", added) for k, v in new.items() if k in old}
def same_policy(a, b, added):
    A, B = archive(a), archive(b)
    if A.keys() != B.keys(): return False
    for n in A:
        if not n.endswith("data.pkl"):
            if A[n] != B[n]: return False
            continue
        (oa, ca), (ob, cb) = pickle_parts(A[n]), pickle_parts(B[n])
        if oa != ob or len(ca) != len(cb): return False
        for x, y in zip(ca, cb):
            if x != without_added(x, y, "", added): return False
    return True
ok=True
for run in ["jt","t","ss"]:
    same = metrics(f"{S}/old/{run}/metrics.jsonl")==metrics(f"{S}/new/{run}/metrics.jsonl")
    added = []
    pol = same_policy(f"{S}/old/{run}/policy.pt", f"{S}/new/{run}/policy.pt", added)
    note = f" (config keys only the new binary has: {', '.join(sorted(set(added)))})" if added else ""
    print(f"train {run}: metrics equal {same}, policy.pt equal {pol}{note}"); ok &= same and pol
for r in ["eval","survival","return","multi","lock_modes"]:
    same = result(f"{S}/old/{r}.json")==result(f"{S}/new/{r}.json")
    print(f"{r}: JSON equal {same}"); ok &= same
print("ALL EQUAL" if ok else "DIFFERENT")
raise SystemExit(0 if ok else 1)
PY
