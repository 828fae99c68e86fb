# Sourced by scripts/test and scripts/demo: the compiler of the Release build
# in build/. clang++ when installed (it builds hamon's Eigen-heavy templates
# in about two thirds of GCC's time, docs/getting-started.md), else g++;
# HAMON_CXX overrides.
rel_cxx="${HAMON_CXX:-}"
if [ -z "$rel_cxx" ]; then
  if command -v clang++ >/dev/null 2>&1; then rel_cxx=clang++; else rel_cxx=g++; fi
fi
