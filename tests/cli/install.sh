#!/usr/bin/env bash
# `cmake --install` into a temporary prefix puts the tools, the man pages (man1, man5) and the
# completions (bash-completion, zsh, fish) in the standard places, and the installed tools run
# the paper's pipeline by themselves (no build folder on PATH).
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
tools=(cdmp-fit cdmp-run lwr-generalize quat-diff make-synthetic cdmp-plot)
prefix="$CDMP_TMP/prefix"
cmake --install "$CDMP_BIN" --prefix "$prefix" >install.log 2>&1 || { cat install.log >&2; fail "cmake --install"; }

for tool in "${tools[@]}"; do
  [ -x "$prefix/bin/$tool" ] || fail "bin/$tool not installed"
  [ -f "$prefix/share/man/man1/$tool.1" ] || fail "share/man/man1/$tool.1 not installed"
  [ -f "$prefix/share/bash-completion/completions/$tool" ] || fail "bash completion of $tool not installed"
  [ -f "$prefix/share/zsh/site-functions/_$tool" ] || fail "zsh completion of $tool not installed"
  [ -f "$prefix/share/fish/vendor_completions.d/$tool.fish" ] || fail "fish completion of $tool not installed"
  cmp -s "$prefix/share/bash-completion/completions/$tool" "$CDMP_SOURCE_DIR/completions/$tool.bash" ||
    fail "the installed bash completion of $tool is not completions/$tool.bash"
done
[ -f "$prefix/share/man/man5/cdmp-formats.5" ] || fail "share/man/man5/cdmp-formats.5 not installed"

# The installed tools, by absolute path, with PATH holding only the installed bin folder.
version=$(sed -nE 's/^project\(cdmp VERSION ([0-9.]+).*/\1/p' "$CDMP_SOURCE_DIR/CMakeLists.txt")
for tool in "${tools[@]}"; do
  expect_status 0 "$prefix/bin/$tool" --version
  head -n1 last.out | grep -qx "$tool (cdmp) $version" || fail "installed $tool --version: $(head -n1 last.out)"
  expect_status 0 "$prefix/bin/$tool" --help
done
export PATH="$prefix/bin:/usr/bin:/bin"
make-synthetic slerp --count 5 -o db.h5 || fail "installed make-synthetic"
lwr-generalize db.h5 --query 40.5 -q -o new.json || fail "installed lwr-generalize"
cdmp-run new.json --dt 0.002 -o new.csv || fail "installed cdmp-run"
make-synthetic slerp --truth 40.5 -o truth.csv || fail "installed make-synthetic --truth"
expect_status 0 quat-diff new.csv truth.csv --tolerance-rad 0.05
make-synthetic slerp --truth 40.5 | cdmp-fit - | cdmp-run - | quat-diff - truth.csv --tolerance-rad 0.05 \
  >pipe.out || fail "installed tools in a pipeline"

# The installed man page renders; the installed bash
# completion completes.
# (into a file: `grep -q` in a pipe may end early and fail mandoc with SIGPIPE under pipefail)
mandoc -Tutf8 "$prefix/share/man/man1/cdmp-fit.1" >page.txt && grep -q "cdmp-fit" page.txt ||
  fail "installed man page does not render"
got=$(bash -c 'source "$1"; COMP_WORDS=(quat-diff --quat-order ""); COMP_CWORD=2; _quat_diff;
               printf "%s " "${COMPREPLY[@]}"' _ "$prefix/share/bash-completion/completions/quat-diff")
[ "$got" = "wxyz xyzw " ] || fail "installed bash completion of quat-diff --quat-order: [$got]"
echo "install: all checks passed"
