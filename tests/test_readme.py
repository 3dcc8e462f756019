"""The README's library quick start runs as written."""

from pathlib import Path

README = Path(__file__).resolve().parents[1] / "README.md"


def test_library_quick_start_runs(tmp_path, monkeypatch):
    text = README.read_text(encoding="utf-8")
    code = text[text.index("## Library quick start") :].split("```python", 1)[1].split("```", 1)[0]
    monkeypatch.chdir(tmp_path)  # it saves skill.npz
    namespace: dict = {}
    exec(compile(code, "README.md", "exec"), namespace)
    assert namespace["skill"].n_increments_ == 30 and (tmp_path / "skill.npz").exists()
