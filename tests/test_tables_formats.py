"""The text tables users have (issue #28, item 6): ``betaverify.tables.read_table`` reads
whitespace-, tab- and semicolon-separated files as well as CSV, one separator per file,
with comments and a header in any encoding, and still refuses binary files."""

from __future__ import annotations

import struct
import zlib

import numpy as np
import pytest

from betaverify.fit import FitError, load_points
from betaverify.render.command import load_vertices
from betaverify.tables import SUFFIXES, read_table

EXPECTED = np.array([[0.0, 1.5], [2.0, -3.25], [4.0, 5e-3]])


def read(path, error=ValueError):
    return read_table(path, what="points", keys=(), error=error)


def one_line_error(path, message: str) -> str:
    """The message ``read`` raises for ``path``, checked to be one line naming the file."""
    with pytest.raises(ValueError, match=message) as info:
        read(path)
    text = str(info.value)
    assert str(path) in text and "\n" not in text, text
    return text


def png_bytes() -> bytes:
    """A real 1x1 PNG image."""
    def chunk(kind: bytes, data: bytes) -> bytes:
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))

    header = struct.pack(">IIBBBBB", 1, 1, 8, 2, 0, 0, 0)
    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", header) + chunk(b"IDAT", zlib.compress(b"\x00\xff\x00\x00"))
            + chunk(b"IEND", b""))


# ============================================================================ separators


@pytest.mark.parametrize("suffix", [".txt", ".dat", ".csv", ".tsv"])
def test_numpy_savetxt_default_output_reads_back_exactly(tmp_path, suffix):
    """savetxt's default is '%.18e' separated by one space: every float64 round-trips."""
    array = np.random.default_rng(28).normal(scale=1e3, size=(20, 3))
    array[0] = [0.0, -0.0, 1e-300]
    path = tmp_path / f"samples{suffix}"
    np.savetxt(path, array)
    assert b"," not in path.read_bytes() and b" " in path.read_bytes()
    np.testing.assert_array_equal(read(path), array)


def test_numpy_savetxt_with_tabs_and_a_header_comment_reads_back_exactly(tmp_path):
    array = np.random.default_rng(6).uniform(-1, 1, size=(7, 2))
    path = tmp_path / "s.tsv"
    np.savetxt(path, array, delimiter="\t", header="x\ty")  # header written as "# x\ty"
    np.testing.assert_array_equal(read(path), array)


@pytest.mark.parametrize("text", [
    pytest.param("0 1.5\n2 -3.25\n4 5e-3\n", id="single spaces"),
    pytest.param("  0    1.5  \n2\t-3.25\n\t4 \t 5e-3\t\n", id="runs of spaces and tabs with blanks at both ends"),
    pytest.param("0\t1.5\r\n2\t-3.25\r\n4\t5e-3\r\n", id="tab separated with CRLF line ends"),
    pytest.param("0;1.5\n2;-3.25\n4;5e-3\n", id="semicolon separated"),
    pytest.param("0 ; 1.5\n2;\t-3.25\n 4 ;5e-3 \n", id="semicolon separated with blanks around cells"),
    pytest.param("0,1.5\n2, -3.25\n4 ,5e-3\n", id="comma separated as before"),
    pytest.param("x y\n0 1.5\n# note\n\n2 -3.25\n4 5e-3 # last\n", id="whitespace separated with header and comments"),
    pytest.param("x;y\n0;1.5\n2;-3.25\n4;5e-3\n", id="semicolon separated with header"),
    pytest.param("x,y\n0 1.5\n2 -3.25\n4 5e-3\n", id="a header's separator need not be the rows' separator"),
])
def test_every_separator_reads_the_same_numbers(tmp_path, text):
    path = tmp_path / "t.txt"
    path.write_text(text, newline="")
    np.testing.assert_array_equal(read(path), EXPECTED)


def test_a_one_column_table_reads_with_any_line_ends(tmp_path):
    path = tmp_path / "t.dat"
    path.write_bytes(b"1\r2\r\n  3  \n")
    np.testing.assert_array_equal(read(path), [[1.0], [2.0], [3.0]])


def test_dat_and_tsv_are_text_table_suffixes():
    assert SUFFIXES[".dat"] == SUFFIXES[".tsv"] == SUFFIXES[".txt"] == SUFFIXES[".csv"] == "csv"


@pytest.mark.parametrize("text, line, message", [
    pytest.param("0,1\n2;3\n", 2, "semicolons here, commas on line 1", id="a semicolon row in a comma file"),
    pytest.param("0,1\n2 3\n", 2, "whitespace here, commas on line 1", id="a whitespace row in a comma file"),
    pytest.param("x y\n0 1\n2 3\n4,5\n", 4, "commas here, whitespace on line 2", id="a comma row in a whitespace file"),
    pytest.param("0;1\n2 3\n", 2, "whitespace here, semicolons on line 1", id="a whitespace row in a semicolon file"),
    pytest.param("0\t1\n# c\n2;3\n", 3, "semicolons here, whitespace on line 1", id="a semicolon row in a tab file"),
    pytest.param("0,1\n2,3;4\n", 2, "commas and semicolons on one line", id="commas and semicolons on one row"),
    pytest.param("1,5;2,5\n", 1, "decimal commas are not read", id="decimal commas in a semicolon file"),
    pytest.param("0;1\n2 3;4\n", 2, "semicolons and whitespace on one line", id="two numbers in one semicolon cell"),
    pytest.param("0 1, 2\n", 1, "commas and whitespace on one line", id="two numbers in one comma cell of the first row"),
])
def test_mixed_separators_are_refused_naming_the_line(tmp_path, text, line, message):
    path = tmp_path / "mixed.csv"
    path.write_text(text)
    error = one_line_error(path, "mixed separators")
    assert f"mixed.csv:{line}: " in error and message in error, error


def test_a_row_of_one_cell_after_wider_rows_is_a_column_count_error_not_a_separator_error(tmp_path):
    path = tmp_path / "t.txt"
    path.write_text("0 1\n2\n")
    one_line_error(path, r"t.txt:2: rows have different numbers of columns \(1 here, 2 on line 1\)")


@pytest.mark.parametrize("text, message", [
    pytest.param("1 2x\n3 4\n", r"t.txt:1: not a row of numbers: '2x' is not a number", id="a typo in the first whitespace row"),
    pytest.param("x y\nx y\n0 0\n", r"t.txt:2: not a row of numbers: 'x'", id="a second header line"),
    pytest.param("0 0\n1 nan\n", r"t.txt:2: 'nan' is not finite", id="nan in a whitespace row"),
    pytest.param("0;0\n1;\n", r"t.txt:2: not a row of numbers: '' is not a number", id="an empty semicolon cell"),
    pytest.param("0 0\n1 1 1\n", "rows have different numbers of columns", id="a ragged whitespace table"),
    pytest.param("0 0\n1_0 1\n", r"t.txt:2: not a row of numbers: '1_0'", id="a digit separator in a whitespace row"),
    pytest.param("x y\n", "no points found", id="a header only"),
])
def test_whitespace_and_semicolon_tables_keep_every_strictness_rule(tmp_path, text, message):
    path = tmp_path / "t.txt"
    path.write_text(text)
    one_line_error(path, message)


# ============================================================================ encodings and binary files


def test_a_latin1_comment_is_skipped(tmp_path):
    path = tmp_path / "t.csv"
    path.write_bytes("# mesur\u00e9 \u00e0 Z\u00fcrich, 20 \u00b0C\n0 1.5\n2 -3.25 # \u00e9t\u00e9\n4 5e-3\n".encode("latin-1"))
    np.testing.assert_array_equal(read(path), EXPECTED)


@pytest.mark.parametrize("encoding", ["latin-1", "cp1252", "utf-8", "shift_jis"])
def test_a_header_in_any_encoding_is_skipped(tmp_path, encoding):
    path = tmp_path / "t.csv"
    header = {"shift_jis": "\u6642\u9593,\u5024"}.get(encoding, "temp\u00e9rature,\u00e9cart")
    path.write_bytes(header.encode(encoding) + b"\n0,1.5\n2,-3.25\n4,5e-3\n")
    np.testing.assert_array_equal(read(path), EXPECTED)


def test_a_byte_order_mark_still_does_not_hide_the_first_row(tmp_path):
    path = tmp_path / "t.txt"
    path.write_bytes(b"\xef\xbb\xbf0 1.5\n2 -3.25\n4 5e-3\n")
    np.testing.assert_array_equal(read(path), EXPECTED)


def test_a_non_ascii_byte_in_a_data_row_is_an_error_naming_the_line(tmp_path):
    path = tmp_path / "t.csv"
    path.write_bytes(b"0,1\n2,3\xb0\n")
    one_line_error(path, r"t.csv:2: not a row of numbers")


@pytest.mark.parametrize("content, message", [
    pytest.param(png_bytes(), r"not a text CSV file \(contains NUL bytes\)", id="a png image"),
    pytest.param(b"0,0\n1,1\x00\n", r"not a text CSV file \(contains NUL bytes\)", id="a NUL byte"),
    pytest.param("0,0\n1,1\n".encode("utf-16"), r"not a text CSV file \(contains NUL bytes\)", id="utf-16 text"),
    pytest.param(b"\x1f\x8b\x08\x08\xff\xff\xff\xff\x02\xff", r"not a text CSV file \(binary data\?", id="binary data without NUL"),
    pytest.param(b"# \x1b[31m\n0,0\n", r"not a text CSV file \(binary data\? control byte 0x1b",
                 id="a control byte even in a comment"),
])
def test_binary_files_are_still_refused(tmp_path, content, message):
    path = tmp_path / "image.csv"
    path.write_bytes(content)
    error = one_line_error(path, message)
    assert error.startswith(f"cannot read {path}: ")


# ============================================================================ the commands that use the reader


def test_render_and_fit_read_a_savetxt_file_the_same_way(tmp_path):
    vertices = np.array([[0.0, 0.0], [1.0, 2.0], [2.0, 0.0], [3.0, 2.0]])
    path = tmp_path / "v.dat"
    np.savetxt(path, vertices, header="x y")
    np.testing.assert_array_equal(load_vertices(path), vertices)
    np.testing.assert_array_equal(load_points(path, what="vertices"), vertices)
    path.write_text("0 0\n1;2\n")
    with pytest.raises(FitError, match="v.dat:2: mixed separators") as fit_error:
        load_points(path, what="vertices")
    with pytest.raises(ValueError) as render_error:
        load_vertices(path)
    assert str(render_error.value) == str(fit_error.value)


def test_an_unknown_suffix_names_the_table_suffixes(tmp_path):
    path = tmp_path / "t.xyz"
    path.write_text("0 0\n")
    one_line_error(path, r"unknown format .xyz; use .csv, .json or .npy \(or a .txt, .dat or .tsv table\)")
