#!/bin/bash
# A gazebake batch as a Slurm job array: task K of N runs the batch with
# --shard K/N and its own manifest; a job that depends on the whole array
# merges the shards' manifests. The outputs and the merged manifest are byte
# for byte those of the same batch run on one machine (docs/batch.md, "Farms").
#
#   tools/farm/slurm-batch.sh --shards N --manifest M.json [--wait] [--sbatch "ARGS"] \
#       -- gazebake batch --viewer V --seeds 0-999 --out 'takes/take_{seed}.glb' [...]
#
# --sbatch passes further options to every sbatch (partition, time, account).
# --wait returns when the merge has run, with its exit status. Shard manifests
# and logs go beside M.json (M.shard-K.json, M.shard-K.log). Prints the job ids.
set -euo pipefail
shards="" manifest="" wait=0 extra=""
while [ $# -gt 0 ]; do
  case "$1" in
    --shards) shards="$2"; shift 2 ;;
    --manifest) manifest="$2"; shift 2 ;;
    --wait) wait=1; shift ;;
    --sbatch) extra="$2"; shift 2 ;;
    --) shift; break ;;
    *) echo "slurm-batch.sh: unknown option '$1'" >&2; exit 2 ;;
  esac
done
if ! [[ "$shards" =~ ^[1-9][0-9]*$ ]] || [ -z "$manifest" ] || [ $# -lt 2 ] || [ "$2" != batch ]; then
  echo "usage: $0 --shards N --manifest M.json [--wait] [--sbatch ARGS] -- GAZEBAKE batch ARGS..." >&2
  exit 2
fi
for arg in "$@"; do
  case "$arg" in
    --shard|--shard=*|--manifest|--manifest=*)
      echo "slurm-batch.sh: the recipe sets $arg itself" >&2; exit 2 ;;
  esac
done
gazebake="$1"
shift 2
manifest="$(realpath -m "$manifest")"
stem="${manifest%.json}"

# The batch's own command, quoted once for the job script.
batch="$(printf '%q ' "$gazebake" batch "$@")"
# Word splitting of $extra is wanted: it is a list of sbatch options.
# shellcheck disable=SC2086
array=$(sbatch --parsable $extra --job-name=gazebake-batch --array="1-$shards" \
  --output="$stem.shard-%a.log" \
  --wrap="$batch --shard \$SLURM_ARRAY_TASK_ID/$shards --manifest $(printf '%q' "$stem").shard-\$SLURM_ARRAY_TASK_ID.json")
array="${array%%;*}"
parts=()
for k in $(seq 1 "$shards"); do parts+=("$stem.shard-$k.json"); done
merge="$(printf '%q ' "$gazebake" merge-manifests --out "$manifest" "${parts[@]}")"
wait_flag=()
[ $wait -eq 1 ] && wait_flag=(--wait)
# shellcheck disable=SC2086
merged=$(sbatch --parsable $extra "${wait_flag[@]}" --job-name=gazebake-merge \
  --dependency="afterok:$array" --kill-on-invalid-dep=yes --output="$stem.merge.log" --wrap="$merge")
echo "array job ${array}, merge job ${merged%%;*}"
