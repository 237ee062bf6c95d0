#!/usr/bin/env bash
# Completions: the committed files under completions/ are what scripts/gen-completions.py makes
# from the tools' own option tables (--cdmp-options-json), each file loads in its shell, and real
# completions in bash and fish give the expected words.
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
tools=(cdmp-fit cdmp-run lwr-generalize quat-diff make-synthetic cdmp-plot)
committed="$CDMP_SOURCE_DIR/completions"

# 1. No drift: regenerate into a scratch folder and compare the whole folder.
paths=()
for tool in "${tools[@]}"; do paths+=("$CDMP_BIN/$tool"); done
python3 "$CDMP_SOURCE_DIR/scripts/gen-completions.py" --out gen "${paths[@]}"
diff -r gen "$committed" >drift.txt ||
  { cat drift.txt >&2; fail "completions/ differs from the tools' options; run scripts/gen-completions.py --out completions <tools>"; }

# 2. The option table dump is hidden from --help and is valid JSON with the choices.
expect_status 0 cdmp-run --help
! grep -q -- --cdmp-options-json last.out || fail "--cdmp-options-json shows in --help"
cdmp-run --cdmp-options-json >opts.json
python3 - <<'PY' || fail "cdmp-run --cdmp-options-json lacks --format and its choices"
import json
app = json.load(open("opts.json"))
fmt = [o for o in app["options"] if o["long"] == ["format"]]
assert fmt and fmt[0]["choices"] == ["auto", "csv", "hdf5"], fmt
assert [p["name"] for p in app["positionals"]] == ["input"], app["positionals"]
PY
# ... with defaults and ranges, which the man pages' OPTIONS sections show (tests/cli/man.sh).
cdmp-fit --cdmp-options-json >fit.json
lwr-generalize --cdmp-options-json >lwr.json
python3 - <<'PY' || fail "--cdmp-options-json lacks a default or range"
import json
fit = {o["long"][0]: o for o in json.load(open("fit.json"))["options"]}
assert fit["basis"]["default"] == "auto", fit["basis"]
assert fit["basis"]["checks"] == ["auto|an integer 2..100000"], fit["basis"]
assert fit["beta-z"]["default"] is None, fit["beta-z"]
assert fit["demo"]["repeatable"] is True, fit["demo"]
lwr = {o["long"][0]: o for o in json.load(open("lwr.json"))["options"]}
assert lwr["method"]["default"] == "paper", lwr["method"]
assert lwr["query"]["excludes"] == ["--queries"], lwr["query"]
PY

# 3. Every file parses in its shell.
for tool in "${tools[@]}"; do
  bash -n "$committed/$tool.bash" || fail "bash -n $tool.bash"
  zsh -n "$committed/_$tool" || fail "zsh -n _$tool"
  fish --no-execute "$committed/$tool.fish" || fail "fish --no-execute $tool.fish"
  head -n1 "$committed/_$tool" | grep -qx "#compdef $tool" || fail "_$tool does not start with #compdef"
done

# 4. Real completions in bash: call the function as bash's completion would.
touch demo-one.csv demo-two.h5
bash_complete() {  # bash_complete FILE FUNCTION WORD...: prints COMPREPLY, one word a line
  local file=$1 fn=$2; shift 2
  bash -c 'source "$1"; fn=$2; shift 2; COMP_WORDS=("$@"); COMP_CWORD=$((${#COMP_WORDS[@]} - 1));
           COMPREPLY=(); "$fn"; printf "%s\n" "${COMPREPLY[@]}"' _ "$file" "$fn" "$@" | sort
}
check() {  # check EXPECTED GOT WHAT
  [ "$1" = "$2" ] || fail "$3: expected [$1], got [$2]"
}
nl=$'\n'
check "auto${nl}csv${nl}hdf5" "$(bash_complete "$committed/cdmp-run.bash" _cdmp_run cdmp-run --format '')" \
  "bash: cdmp-run --format <TAB>"
check "csv" "$(bash_complete "$committed/cdmp-run.bash" _cdmp_run cdmp-run --format = c)" \
  "bash: cdmp-run --format=c<TAB>"
check "--integrator" "$(bash_complete "$committed/cdmp-run.bash" _cdmp_run cdmp-run --integ)" \
  "bash: cdmp-run --integ<TAB>"
check "demo-one.csv${nl}demo-two.h5" "$(bash_complete "$committed/cdmp-fit.bash" _cdmp_fit cdmp-fit demo-)" \
  "bash: cdmp-fit demo-<TAB> (the input file)"
check "demo-one.csv${nl}demo-two.h5" "$(bash_complete "$committed/cdmp-fit.bash" _cdmp_fit cdmp-fit -o demo-)" \
  "bash: cdmp-fit -o demo-<TAB>"
check "" "$(bash_complete "$committed/cdmp-fit.bash" _cdmp_fit cdmp-fit --basis '')" \
  "bash: cdmp-fit --basis <TAB> (a number: nothing to offer)"
check "slerp${nl}valve" "$(bash_complete "$committed/make-synthetic.bash" _make_synthetic make-synthetic '')" \
  "bash: make-synthetic <TAB> (the subcommands)"
check "--radius" "$(bash_complete "$committed/make-synthetic.bash" _make_synthetic make-synthetic valve --rad)" \
  "bash: make-synthetic valve --rad<TAB> (an option of the subcommand)"
check "" "$(bash_complete "$committed/make-synthetic.bash" _make_synthetic make-synthetic slerp --rad)" \
  "bash: make-synthetic slerp --rad<TAB> (valve's option is not slerp's)"
check "karcher${nl}median" "$(bash_complete "$committed/lwr-generalize.bash" _lwr_generalize lwr-generalize --mean '')" \
  "bash: lwr-generalize --mean <TAB>"

# 5. A real completion in fish.
got=$(fish -c "source $committed/cdmp-run.fish; complete -C 'cdmp-run --integrator '" | cut -f1 | sort)
check "euler${nl}rk4" "$got" "fish: cdmp-run --integrator <TAB>"
got=$(fish -c "source $committed/make-synthetic.fish; complete -C 'make-synthetic '" | cut -f1 | sort)
check "slerp${nl}valve" "$got" "fish: make-synthetic <TAB>"
echo "completions: OK"
