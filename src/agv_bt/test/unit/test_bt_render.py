"""render_tree: the tree prints (ASCII) and writes dot without a robot or a master."""
from agv_bt import render


def test_render_prints_ascii_and_writes_dot(tmp_path, capsys):
    dot_file = tmp_path / "tree.dot"
    assert render.main(["--dot", str(dot_file)]) == 0
    out = capsys.readouterr().out
    lines = [line.strip() for line in out.splitlines() if line.strip()]
    assert lines[:4] == ["-^- Root", "{-} Sequence 1", "--> Look towards Landmarks", "{o} Fallback"]
    assert "--> Robot Detected = 0" in lines and "--> Look straight" in lines
    assert lines.index("{-} Search") < lines.index("{-} Sequence 2")     # bt.yaml: risk with the search
    dot = dot_file.read_text()
    assert dot.startswith("digraph")
    for name in ("Look towards Landmarks", "Look towards Closest Robot", "Look straight", "Fallback",
                 "Look towards Unseen Sector"):
        assert name in dot
    assert dot.count("->") == 12         # thirteen nodes (the paper's ten and the search branch), twelve edges
