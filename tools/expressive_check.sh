#!/usr/bin/env bash
# The main job (graphs/video.yaml, feedback_delay=4: a repeatable run) on the expressive pool's
# check clips (models/teacher.yaml: never trained on) and on the two sample clips, scored beside
# MediaPipe FaceLandmarker by ../shared/tools/score_expr_set.py (the check clips) and
# `dde compare` (the sample clips). Extra arguments go to every `dde run`, e.g. another model:
#
#   tools/expressive_check.sh OUT_DIR [--set regress.model=build/dde_teacher.bin ...]
#   GRAPH=my_graph.yaml tools/expressive_check.sh OUT_DIR     # another graph with the same node names
set -euo pipefail
cd "$(dirname "$0")/.."
[[ $# -ge 1 && $1 != -* ]] || { sed -n '2,8p' "$0" | sed 's/^# \{0,1\}//'; exit 2; }
out=$1; shift
data=${DDE_DATA_DIR:-../shared/data}
scorer=$data/../tools/score_expr_set.py
[[ -x build/dde ]] || { echo "expressive_check.sh: build/dde is missing (run tools/setup.sh)" >&2; exit 1; }
[[ -f $scorer ]] || { echo "expressive_check.sh: no $scorer" >&2; exit 1; }
/usr/bin/python3 -c "import numpy" 2>/dev/null || { echo "expressive_check.sh: the scorer needs NumPy (apt-get install python3-numpy)" >&2; exit 1; }
mkdir -p "$out"
run() {  # CLIP NAME
  build/dde run "${GRAPH:-graphs/video.yaml}" --set source.path="$1" --set record.path="$out/$2.jsonl" \
    --set csv.path="$out/$2.csv" --set overlay.path="$out/$2.mp4" --set feedback_delay=4 "${@:3}" > "$out/$2.log" 2>&1 ||
    { echo "expressive_check.sh: dde run failed on $1 (see $out/$2.log)" >&2; exit 1; }
}
pairs=()
while read -r clip; do
  key=$(dirname "$clip")__$(basename "${clip%.*}")
  run "$data/expressive/$clip" "$key" "$@"
  pairs+=("$key=$out/$key.jsonl:$data/ref/mediapipe/expressive/$key.csv.gz")
done < <(sed -n '/^  check:/,/^[^ ]/p' models/teacher.yaml | sed -n 's/^ *- *\([^ #]*\).*/\1/p')
/usr/bin/python3 "$scorer" "${pairs[@]}" | tee "$out/checks.txt"
for clip in cap12_edit cap13_edit2; do
  run "$data/videos/$clip.mp4" "$clip" "$@"
  echo "== $clip"
  build/dde compare --tracks "$out/$clip.jsonl" --reference "$data/ref/mediapipe/$clip.csv.gz" | tee "$out/$clip.txt"
done
