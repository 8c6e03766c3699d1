#!/usr/bin/env bash
# The AVX2 object of libgppc.a (src/rasterize_avx2.cpp, compiled with -mavx2) must define no
# symbol that baseline code could link to: an inline function of a shared header, emitted there
# too, is one symbol, and the linker may keep the AVX2 copy, which a CPU without AVX2 cannot
# run. Every symbol it defines with external linkage must be rasterPassAvx2 or name a type or
# function of gppc::detail::avx2 (unique to that file). Exits 77 (skipped) without that object.
#   bash tests/avx2_symbols.sh LIBGPPC
set -euo pipefail
lib=$1
symbols=$(nm -C --defined-only "$lib" | awk '/^rasterize_avx2\.cpp\.o:$/ {inside = 1; next} /:$/ {inside = 0} inside && NF >= 3')
if [[ -z "$symbols" ]]; then
  echo "no rasterize_avx2.cpp.o in $lib (not x86-64, or GPPC_AVX2_KERNELS off): nothing to check"
  exit 77
fi
# nm's upper-case types, and u, v and w, are external; the rest are local to the object.
external=$(awk '$2 ~ /^[A-Zuvw]$/ { $1 = ""; $2 = ""; print substr($0, 3) }' <<<"$symbols")
foreign=$(grep -v -e '^gppc::detail::rasterPassAvx2(' -e 'gppc::detail::avx2::' <<<"$external" || true)
if [[ -n "$foreign" ]]; then
  echo "rasterize_avx2.cpp.o defines symbols baseline code may link to:"
  echo "$foreign"
  exit 1
fi
echo "rasterize_avx2.cpp.o: $(wc -l <<<"$external") external symbols, all its own"
