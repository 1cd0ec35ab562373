#!/bin/bash
# The data study of the DDE paper's Fig. 7 for the 2D landmark regressor: validation NME
# (--box landmarks) against the number of training faces, on the real photos alone and with
# their synthesized copies (the configuration's `synthesis:` section; needs the fit cache of
# `dde fit`). Writes OUT/data_study.csv and, when python3-matplotlib is installed, the plot
# OUT/data_study.png.
#
#   tools/data_study.sh [CONFIG] [OUT] [COUNTS...]
#   tools/data_study.sh models/cpr2d.yaml build/data_study 100 250 500 946
#
# Each training takes minutes (the full set: models/cpr2d.md); progress goes to OUT/*.log, and
# a rerun reuses the models already trained there.
set -euo pipefail
config=${1:-models/cpr2d.yaml}
out=${2:-build/data_study}
shift $(( $# >= 2 ? 2 : $# ))
counts=${*:-100 250 500 946}
dde=${DDE:-build/dde}
faces=${DDE_DATA_DIR:-../shared/data}/faces
mkdir -p "$out"
echo "faces,synthesis,training_images,mean_nme,median_nme,train_seconds" > "$out/data_study.csv"
for n in $counts; do
  for kind in real synthesized; do
    tag=${kind}_$n
    flag=$([ $kind = real ] && echo --no-synthesis || echo)
    if [ -f "$out/$tag.bin" ] && grep -q '^trained' "$out/$tag.log" 2> /dev/null; then
      echo "[data study] $n faces, $kind: reusing $out/$tag.bin" >&2   # a rerun resumes
    else
      echo "[data study] $n faces, $kind: training (log $out/$tag.log)" >&2
      $dde train --config "$config" --max-faces "$n" $flag --out "$out/$tag.bin" > "$out/$tag.log" 2>&1
    fi
    seconds=$(grep -o 'MB, [0-9]* s$' "$out/$tag.log" | grep -o '[0-9]* s$' | cut -d' ' -f1)
    images=$(grep -o 'trained [^:]*: [0-9]* images' "$out/$tag.log" | grep -o '[0-9]* images' | cut -d' ' -f1)
    row=$($dde eval --images "$faces" --out "$out/pred_$tag" --box landmarks --split validation --model "$out/$tag.bin" \
          --no-dlib 2>/dev/null | grep '^dde cpr2d')
    mean=$(echo "$row" | awk '{print $4}' | tr -d '%')
    median=$(echo "$row" | awk '{print $5}' | tr -d '%')
    echo "$n,$kind,$images,$mean,$median,$seconds" >> "$out/data_study.csv"
    echo "[data study] $n faces, $kind: $images training images, mean $mean%, median $median% ($seconds s)" >&2
  done
done
python=${PYTHON:-/usr/bin/python3}  # Debian's, where apt-get puts python3-matplotlib
if $python -c 'import matplotlib' 2> /dev/null; then
  $python "$(dirname "$0")/plot_data_study.py" "$out/data_study.csv" "$out/data_study.png"
else
  echo "[data study] python3-matplotlib is not installed: no plot (apt-get install python3-matplotlib)" >&2
fi
