#!/usr/bin/env bash
# The batched plant's kernels are compiled once per instruction set (src/sim/CMakeLists.txt). Code
# they share with each other, xsimd's scalar helpers such as the trigonometric range reduction, is
# emitted by each kernel unit and the linker keeps one copy. That copy must be the SSE2 one, or a CPU
# without AVX would meet an AVX instruction there. This checks a linked program: every xsimd function
# that is not specific to one instruction set must be free of VEX/EVEX instructions (v-prefixed
# mnemonics), while the AVX-512 kernel itself must use zmm registers (so that the check can see them).
# The functions checked are those the AVX2 and AVX-512 kernel objects define weakly (inline code any
# unit may also emit) whose names carry no instruction set.
# Usage: check_batch_kernels.sh PROGRAM OBJECT...   (the objects: those of the sim library; only the
# batch_kernel_avx* ones are read)
set -euo pipefail
prog=$1
shift
bad=0
objs=()
# CTest hands a generator expression's list as one argument joined by ';'.
for arg in "$@"; do
  IFS=';' read -ra parts <<< "$arg"
  for o in "${parts[@]}"; do [[ "$o" == *batch_kernel_avx* ]] && objs+=("$o"); done
done
[ ${#objs[@]} -eq 2 ] || { echo "expected the two AVX kernel objects, got: ${objs[*]:-none}"; exit 1; }
shared=$(nm "${objs[@]}" | awk '$2 ~ /^[Ww]$/ && $3 !~ /(sse|avx)/ {print $3}' | sort -u |
         while read -r s; do nm "$prog" | awk -v s="$s" '$3 == s && $2 ~ /^[TtWw]$/ {print s}'; done)
[ -n "$shared" ] || { echo "no shared xsimd functions in $prog (nothing to check?)"; exit 1; }
for s in $shared; do
  n=$(objdump -d --no-show-raw-insn --disassemble="$s" "$prog" | grep -cE '^\s+[0-9a-f]+:\s+v[a-z0-9]+' || true)
  echo "$(c++filt "$s"): $n VEX/EVEX instructions"
  [ "$n" -eq 0 ] || bad=1
done
kernel=$(nm "$prog" | awk '$3 ~ /StepKernel.*avx512f/ {print $3}' | head -n 1)
[ -n "$kernel" ] || { echo "no AVX-512 kernel in $prog"; exit 1; }
z=$(objdump -d --no-show-raw-insn --disassemble="$kernel" "$prog" | grep -c zmm || true)
echo "AVX-512 kernel: $z instructions on zmm registers"
[ "$z" -gt 0 ] || bad=1
exit $bad
