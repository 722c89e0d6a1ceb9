#!/usr/bin/env bash
# Builds the C and C++ examples and the C test of bad calls against sph-capi, each linked
# statically (libsph_capi.a) and dynamically (libsph_capi.so), runs them on a small case and
# checks that they print the state hash `sph run` prints on the same case; then the coupled
# spring. Needs cc and c++ (CI installs them if missing). Usage: sph-capi/examples/run.sh
set -euo pipefail
cd "$(dirname "$0")/../.."
cargo build --release -p sph-capi -p sph-host
lib=target/release
out=target/capi-examples
mkdir -p "$out"
case_file=sph-capi/tests/data/small_plate.toml
# What a Rust static library needs from the system (cargo rustc --print native-static-libs).
sys_libs="-lgcc_s -lutil -lrt -lpthread -lm -ldl -lc"
flags="-O2 -Wall -Wextra -Werror -Isph-capi/include"
for link in static dynamic; do
  if [ "$link" = static ]; then
    libs="$lib/libsph_capi.a $sys_libs"
  else
    libs="-L$lib -lsph_capi -Wl,-rpath,$PWD/$lib -lm"
  fi
  cc -std=c11 $flags sph-capi/examples/hello.c -o "$out/hello_$link" $libs
  c++ -std=c++17 $flags sph-capi/examples/hello.cpp -o "$out/hello_cpp_$link" $libs
  cc -std=c11 $flags sph-capi/tests/bad_calls.c -o "$out/bad_calls_$link" $libs
  cc -std=c11 $flags sph-capi/examples/spring.c -o "$out/spring_$link" $libs
done
if [ -n "$(ldd "$out/hello_static" | grep sph_capi || true)" ]; then
  echo "FAILED: hello_static is linked to the shared library" >&2; exit 1
fi
ldd "$out/hello_dynamic" | grep -q libsph_capi.so \
  || { echo "FAILED: hello_dynamic is not linked to libsph_capi.so" >&2; exit 1; }

want=$(target/release/sph run "$case_file" --quiet --threads 1 --out "$out/sph_run" --force \
  | sed -n 's/^state-hash: //p')
echo "sph run:            $want"
for link in static dynamic; do
  for prog in hello hello_cpp; do
    got=$("$out/${prog}_$link" "$case_file" | tee "$out/${prog}_$link.log" | sed -n 's/^state-hash: //p')
    printf '%-19s %s\n' "${prog} ($link):" "$got"
    if [ "$got" != "$want" ]; then
      cat "$out/${prog}_$link.log"
      echo "FAILED: ${prog} ($link) printed another state hash than sph run" >&2; exit 1
    fi
  done
  "$out/bad_calls_$link" "$case_file" > "$out/bad_calls_$link.log" \
    || { cat "$out/bad_calls_$link.log"; echo "FAILED: bad calls ($link)" >&2; exit 1; }
  tail -n 1 "$out/bad_calls_$link.log" | sed "s/^/bad calls ($link): /"
done
# An override changes the case and the hash alike.
want=$(target/release/sph run "$case_file" --quiet --threads 1 --set run.t_end=0.2 \
  --out "$out/sph_run_short" --force | sed -n 's/^state-hash: //p')
got=$("$out/hello_static" "$case_file" run.t_end=0.2 | sed -n 's/^state-hash: //p')
[ "$got" = "$want" ] || { echo "FAILED: with run.t_end=0.2: $got, sph run: $want" >&2; exit 1; }
echo "with run.t_end=0.2: $got (sph run: the same)"
"$out/spring_static" "$case_file"
