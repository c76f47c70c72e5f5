#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# verilator --lint-only -Wall on every module of rtl/, each as the top, in the
# default format and in 5/10; waivers live in the sources with a comment.
set -euo pipefail
cd "$(dirname "$0")/.."
dirs=$(find rtl -type d | sed 's/^/-y /' | tr '\n' ' ')
fail=0
count=0
for f in $(find rtl -name '*.v' | sort); do
  top=$(basename "$f" .v)
  sets=("" "-GEXP_W=5 -GMAN_W=10")
  grep -q "parameter ARCH" "$f" && sets+=("-GARCH=1" "-GARCH=1 -GEXP_W=5 -GMAN_W=10"
                                          "-GARCH=2" "-GARCH=2 -GEXP_W=5 -GMAN_W=10")
  # a box format apart from the triangle format; a conversion each way
  grep -q "parameter BOX_EXP_W" "$f" && sets+=("-GBOX_EXP_W=5 -GBOX_MAN_W=10"
                                               "-GARCH=1 -GBOX_EXP_W=8 -GBOX_MAN_W=15")
  # packed storage: 16-bit boxes and 24-bit triangles (32-byte records), FP32 (64)
  grep -q "parameter PACKED" "$f" && sets+=("-GPACKED=1" "-GPACKED=1 -GEXP_W=8 -GMAN_W=15")
  grep -q "parameter PACKED" "$f" && grep -q "parameter BOX_EXP_W" "$f" \
    && sets+=("-GPACKED=1 -GEXP_W=8 -GMAN_W=15 -GBOX_EXP_W=5 -GBOX_MAN_W=10"
              "-GARCH=1 -GPACKED=1 -GEXP_W=8 -GMAN_W=15 -GBOX_EXP_W=5 -GBOX_MAN_W=10")
  # quantized two-BVH nodes (storage quantized): 8-bit counts in 8/15, 6-bit in 5/10
  grep -q "parameter QUANT" "$f" && grep -q "parameter BOX_EXP_W" "$f" \
    && sets+=("-GPACKED=1 -GQUANT=8 -GEXP_W=8 -GMAN_W=17 -GBOX_EXP_W=8 -GBOX_MAN_W=15"
              "-GPACKED=1 -GQUANT=6 -GBOX_EXP_W=5 -GBOX_MAN_W=10")
  grep -q "parameter QK" "$f" && grep -q "module tni_qbox_dec" "$f" \
    && sets+=("-GEXP_W=5 -GMAN_W=10 -GQK=11" "-GEXP_W=8 -GMAN_W=15 -GQK=2")
  grep -q "parameter OUT_EXP_W" "$f" && sets+=("-GOUT_EXP_W=5 -GOUT_MAN_W=10"
                                               "-GOUT_EXP_W=8 -GOUT_MAN_W=23")
  # the latency options: IST lanes, node L1s whose hits pass misses (tni_top, tni_sys),
  # and the blocks' own parameters
  grep -q "parameter IST_LANES" "$f" && sets+=("-GIST_LANES=2 -GL1T_OOO=1" "-GARCH=2 -GIST_LANES=4 -GL1T_OOO=1")
  grep -q "module tni_ist " "$f" && sets+=("-GLANES=2" "-GLANES=4 -GEXP_W=5 -GMAN_W=10 -DTNI_CHECKS --assert")
  grep -q "module tni_l1 " "$f" && sets+=("-GOOO=1" "-GOOO=1 -GSETS=1 -GWAYS=1 -DTNI_CHECKS --assert")
  # the memory port's order: round robin in tni_top and tni_sys (the default takes the
  # triangle misses first), a priority class in the arbiters
  grep -q "parameter MEM_IST_FIRST" "$f" && sets+=("-GMEM_IST_FIRST=0")
  # the ray dealing: to any TRV with room, and blocks that never spill on three TRVs
  grep -q "parameter RAY_BLOCK" "$f" && sets+=("-GRAY_BLOCK=0" "-GRAY_BLOCK=5 -GRAY_SPILL_DIV=0 -GN_TRV=3")
  grep -q "parameter FIRST " "$f" && sets+=("-GN=3 -GFIRST=6" "-GN=3 -GFIRST=6 -DTNI_CHECKS --assert")
  # the checks (`TNI_CHECKS, as the benches build them) are linted too
  grep -q "TNI_CHECKS" "$f" && sets+=("-DTNI_CHECKS --assert")
  for params in "${sets[@]}"; do
    # a set applies where the module has every parameter it sets
    applies=1
    for g in $params; do
      case $g in -G*) n=${g#-G}; n=${n%%=*}; grep -q "parameter $n\b" "$f" || applies=0;; esac
    done
    if [ $applies -eq 1 ]; then
      if ! out=$(verilator --lint-only -Wall -Irtl/include $dirs --top-module "$top" $params "$f" 2>&1); then
        echo "lint: $f ${params:-(defaults)}"; echo "$out" | grep -v '^ *\.\.\.' | head -n 30; fail=1
      fi
      count=$((count + 1))
    fi
  done
done
[ $fail -eq 0 ] && echo "lint: $count module/parameter sets clean (verilator -Wall)"
exit $fail
