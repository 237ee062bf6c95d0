# HDF5 files with a user block before the superblock (h5py userblock_size, h5jam): the signature
# at 512, 1024, ... up to 512 KiB. Detected by path, on stdin from a file (also one read past its
# start), and through a pipe, each read as the file without a user block is. A CSV that ends
# before the offsets reads the same by path and through a pipe.
source "$CDMP_SOURCE_DIR/tests/cli/lib.sh"
py=$(python_with_h5py)

make-synthetic slerp --count 3 --angle-max 30 --rate 100 --no-provenance -o db.h5
make-synthetic slerp --count 3 --angle-max 30 --rate 100 --no-provenance -o db.csv
cdmp-fit --no-provenance db.h5 -o want.json

# ub-SIZE.h5: db.h5's groups and attributes copied into a file with a user block of SIZE bytes.
"$py" - <<'PY'
import h5py
for size in (512, 65536, 524288):
    with h5py.File("db.h5", "r") as src, h5py.File(f"ub-{size}.h5", "w", userblock_size=size) as dst:
        dst.attrs.update(src.attrs)
        for key in src:
            src.copy(key, dst)
PY
for size in 512 65536 524288; do
  f=ub-$size.h5
  # the signature is where the user block ends
  [ "$(od -An -c -j "$size" -N 4 "$f" | tr -d ' ')" = "211HDF" ] || fail "$f: no signature at $size"
  cdmp-fit --no-provenance "$f" -o path.json || fail "$f by path"
  cmp -s path.json want.json || fail "$f by path: not the fit of db.h5"
  cdmp-fit --no-provenance - -o stdin.json <"$f" || fail "$f on stdin"
  cmp -s stdin.json want.json || fail "$f on stdin: not the fit of db.h5"
  cat "$f" | cdmp-fit --no-provenance - -o pipe.json || fail "$f through a pipe"
  cmp -s pipe.json want.json || fail "$f through a pipe: not the fit of db.h5"
  # stdin a regular file whose offset is past its start: the input begins there
  { printf 'X'; cat "$f"; } >"x$f"
  { head -c 1 >/dev/null; cdmp-fit --no-provenance - -o offset.json; } <"x$f" ||
    fail "$f on stdin after one byte"
  cmp -s offset.json want.json || fail "$f on stdin after one byte: not the fit of db.h5"
done

# A CSV shorter than 4 KiB through a pipe and on stdin.
head -c 3000 db.csv | sed '$d' >short.csv
cdmp-fit --no-provenance short.csv -o short-path.json || fail "short.csv by path"
cdmp-fit --no-provenance - -o short-pipe.json < <(cat short.csv) || fail "short.csv through a pipe"
cmp -s short-path.json short-pipe.json || fail "short.csv: path and pipe differ"
