# Sourced by the scripts that retrain and measure family models (retrain_spread.sh,
# retrain_tries.sh, larger_set.sh): a manifest's recorded command with some flags replaced, and
# the two evaluations every try is measured by (docs/results.md). They run "$bin" (the caller's
# obspace binary) and print nothing on stdout.

# The manifest's command KEY with each "--flag value" of the rest replaced (each flag must occur
# once). The caller runs it with its own binary in place of the recorded build/bin/obspace.
command_of() {  # manifest key [flag value ...]
  python3 - "$@" <<'PY'
import json, re, sys
c = json.load(open(sys.argv[1]))[sys.argv[2]]
for flag, value in zip(sys.argv[3::2], sys.argv[4::2]):
    c, k = re.subn(flag + r" \S+", flag + " " + value, c)
    assert k == 1, (flag, c)
print(c)
PY
}

# The ablation's yardstick (docs/learning.md): certified, evaluation seed 1, 1000 tasks per alpha.
yardstick_run() {  # family json nn-args...
  local f=$1 json=$2
  shift 2
  "$bin" evaluate --family "$f" --protocol family --methods nn:100 --alphas 0.8,0.9,0.95 \
    --certify 0.05 --tasks 1000 --truth 20000 --seed 1 "$@" --json "$json" >/dev/null
}

# The gap's evaluation (scripts/oracle_gap.sh's for nn): certified, with the oracle, 300 tasks
# per alpha on evaluation seed SEED.
gap_run() {  # family seed json nn-args...
  local f=$1 s=$2 json=$3
  shift 3
  "$bin" evaluate --family "$f" --protocol family --methods nn:100,oracle --alphas 0.8,0.9,0.95 \
    --certify 0.05 --tasks 300 --truth 20000 --seed "$s" "$@" --json "$json" >/dev/null
}
