"""experiments/bench_sections.py: a benchmark's --write replaces only its own table."""

from experiments.bench_sections import section_head, write_section

from .conftest import ROOT

SECTIONS = [("Fitting", "bench_fit.py", "fitting"), ("Surface evaluation", "bench_surface.py", "surfaces")]


def test_writing_a_committed_table_again_leaves_the_report_as_it_is(tmp_path):
    text = (ROOT / "reports" / "bench.md").read_text()
    copy = tmp_path / "bench.md"
    copy.write_text(text)
    for title, script, notes in SECTIONS:
        head = section_head(title, script)
        start = text.index(head) + len(head)
        table = text[start : text.index(f"\nNotes ({notes}):", start)]
        assert table.count("\n|") >= 3, title  # a table, not an empty span
        write_section(copy, table, title=title, script=script, notes=notes)
        assert copy.read_text() == text, title
        write_section(copy, "| new |\n", title=title, script=script, notes=notes)
        changed = copy.read_text()
        assert "| new |" in changed and table not in changed and f"Notes ({notes}):" in changed
        copy.write_text(text)


def test_a_section_without_notes_ends_at_the_next_section_and_a_new_one_is_appended(tmp_path):
    path = tmp_path / "bench.md"
    head = section_head("Surface evaluation", "bench_surface.py")
    path.write_text("# Benchmarks\n" + head + "old\n\n## Fitting\n\nkept\n")
    write_section(path, "new\n", title="Surface evaluation", script="bench_surface.py", notes="surfaces")
    assert path.read_text() == "# Benchmarks\n" + head + "new\n\n## Fitting\n\nkept\n"
    write_section(path, "fit\n", title="Other", script="bench_other.py", notes="other")
    assert path.read_text().endswith("kept\n" + section_head("Other", "bench_other.py") + "fit\n")
    fresh = tmp_path / "none.md"
    write_section(fresh, "t\n", title="Other", script="bench_other.py", notes="other")
    assert fresh.read_text() == "# Benchmarks\n" + section_head("Other", "bench_other.py") + "t\n"
