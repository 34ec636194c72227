#!/usr/bin/env bash
# Fails when an #include crosses the layers of src/scanvdb (docs/BUILDING.md, "Layers"):
# each area may include only itself and the areas listed for it below. Also: core/ and the
# headers of io/ stay free of OpenVDB (readers know files, not grids).
set -euo pipefail
cd "$(dirname "$0")/.."

declare -A allowed=(
  [core]="core"
  [io]="core io"
  [volume]="core io volume"
  [render]="core volume render"
  [store]="core volume store"
  [output]="core volume render output"
  [view]="core io volume render store output view"
  [analysis]="core volume render analysis"
)

status=0
for dir in src/scanvdb/*/; do
  area=$(basename "$dir")
  if [ -z "${allowed[$area]+set}" ]; then
    echo "check_layers: $dir is not a known area: add it to this script and docs/BUILDING.md"
    status=1
    continue
  fi
  while IFS=: read -r file line text; do
    used=$(sed -E 's@.*[<"]scanvdb/([a-z]+)/.*@\1@' <<<"$text")
    if ! grep -qw "$used" <<<"${allowed[$area]}"; then
      echo "check_layers: $file:$line: $area/ must not include $used/ ($text)"
      status=1
    fi
  done < <(grep -nE '^#include [<"]scanvdb/[a-z]+/' -r "$dir" || true)
done

# OpenVDB stays out of core/ and out of the scan readers' interface.
while IFS= read -r hit; do
  echo "check_layers: $hit: OpenVDB in a layer that must not know grids"
  status=1
done < <(grep -nE '^#include [<"](openvdb|nanovdb)/' src/scanvdb/core/* src/scanvdb/io/*.h || true)

[ "$status" -eq 0 ] && echo "check_layers: includes follow the layers"
exit "$status"
