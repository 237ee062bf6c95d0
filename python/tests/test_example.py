"""examples/python/generalize.py runs headless and writes its figure."""

import subprocess
import sys

import cdmp


def test_generalize_example_writes_a_png(source_dir, database, tmp_path):
    png = tmp_path / "generalize.png"
    done = subprocess.run([sys.executable, str(source_dir / "examples/python/generalize.py"),
                           str(database), "--query", "40.5", "-o", str(png)],
                          capture_output=True, text=True, check=False)
    assert done.returncode == 0, done.stderr
    assert "11 demos" in done.stdout and f"wrote {png}" in done.stdout
    data = png.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 10000


def test_every_public_name_has_a_docstring_and_a_stub(source_dir):
    stub = (source_dir / "python/cdmp/__init__.pyi").read_text()
    for name in cdmp.__all__:
        obj = getattr(cdmp, name)
        assert obj.__doc__ and len(obj.__doc__) > 40, name
        assert f"def {name}(" in stub or f"class {name}(" in stub or f"class {name}:" in stub, name
    for cls in (cdmp.Trajectory, cdmp.CartesianDmp, cdmp.Runner, cdmp.Database):
        for member, value in vars(cls).items():
            if not member.startswith("_"):
                assert value.__doc__, f"{cls.__name__}.{member}"
                assert f" {member}" in stub, f"{cls.__name__}.{member} missing in the stub"


def test_the_python_bench_runs(source_dir):
    done = subprocess.run([sys.executable, str(source_dir / "bench/python_bench.py"), "--quick"],
                          capture_output=True, text=True, check=False)
    assert done.returncode == 0, done.stderr
    assert "x C++" in done.stdout and "overhead of one Runner.step call" in done.stdout


def test_the_readme_python_block_runs(source_dir, database, tmp_path):
    readme = (source_dir / "README.md").read_text()
    section = readme.split("\n## Python\n", 1)[1]
    block = section.split("```python\n", 1)[1].split("```", 1)[0]
    assert 'align="dtw"' in block and "start_position" in block and "gpr" in block
    (tmp_path / "db.h5").symlink_to(database)
    done = subprocess.run([sys.executable, "-c", block], cwd=tmp_path, capture_output=True,
                          text=True, check=False)
    assert done.returncode == 0, done.stderr
