#!/usr/bin/env bash
# GPU check of the population trainer, for a machine with a CUDA GPU (under 5 minutes).
#
#   bash benchmarks/gpu_check.sh            # from the repository root or anywhere
#
# Needs only the project's own set-up with a CUDA build of torch (pip install -e . with a CUDA
# torch wheel); it installs nothing and reaches no network. It prints:
#   1. run-updates/s of a TD3 population update at 400-300 (batch 200) for N = 1, 10, 50, 200
#      on the GPU, and the CPU single-run figure the target (N = 200 >= 50x CPU) is relative to;
#   2. a short population training run (8 seeds, learner on the GPU, envs on the CPU).
set -euo pipefail
cd "$(dirname "$0")/.."
export PYTHONPATH="$PWD" MUJOCO_GL="${MUJOCO_GL:-egl}" OMP_NUM_THREADS=1
PYTHON="${PYTHON:-python}"

"$PYTHON" - <<'PY'
import torch
import aac_rl
assert torch.cuda.is_available(), "no CUDA device visible to torch (is this torch a CUDA build?)"
print(f"torch {torch.__version__}, {torch.cuda.get_device_name()}, aac_rl from {aac_rl.__file__}")
PY

echo "== 1. update speed, 400-300, batch 200 (GPU, then the CPU single run) =="
timeout 180 "$PYTHON" benchmarks/population_speed.py --hidden 400-300 --sizes 1 10 50 200 \
    --device cuda --repeats 20 --rounds 3
timeout 60 "$PYTHON" benchmarks/population_speed.py --hidden 400-300 --sizes 1 \
    --device cpu --repeats 10 --rounds 2

echo "== 2. a short population run on the GPU (8 seeds x 1500 frames) =="
run_dir="$(mktemp -d)"
timeout 150 "$PYTHON" -m aac_rl.cli train algo=td3 'seeds=[0,1,2,3,4,5,6,7]' device=cuda \
    total_frames=1500 algo.init_random_frames=500 checkpoint_every=1500 eval_every=750 \
    eval_episodes=2 buffer_size=2000 logger=none progress=false output_dir="$run_dir" \
    | "$PYTHON" -c "import json, sys; s = json.load(sys.stdin); print({m: (r['frames'], r['eval/success_rate'], round(r['time/update_s'], 1)) for m, r in s.items()})"
ls "$run_dir"/seed0
rm -rf "$run_dir"
echo "gpu_check: done"
