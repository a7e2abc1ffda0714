"""`sim`'s command line: numbers out of range and malformed endpoints exit
2 with one line naming the option, before any socket is opened."""

import pytest

from sim.cli import build_parser, main


@pytest.mark.parametrize("argv, words", [
    (["--duration", "-5"], "--duration=-5.0: must be a number of sim seconds > 0"),
    (["--duration", "0"], "--duration=0.0"),
    (["--duration", "nan"], "--duration=nan"),
    (["--speed", "0"], "--speed=0.0: must be a number in (0, 1000]"),
    (["--speed", "-1"], "--speed=-1.0"),
    (["--speed", "1000.5"], "--speed=1000.5"),
    (["--speed", "inf"], "--speed=inf"),
    (["--param", "COM_OBL_RC_ACT=nan"], "is not a finite number"),
    (["--endpoint", "udpin:127.0.0.1:99999"], "port 99999 is out of range; the port must be 1-65535"),
    (["--endpoint", "foo:bar"], "unsupported kind 'foo'; the SITL speaks udpout:HOST:PORT or udpin:HOST:PORT"),
    (["--endpoint", ""], "endpoint '': empty"),
])
def test_bad_arguments_exit_2_with_one_line_naming_the_option(argv, words, capsys):
    assert main(argv) == 2
    (line,) = capsys.readouterr().err.strip().splitlines()
    assert line.startswith("sim: ") and words in line, line


def test_the_bounds_are_inclusive_at_the_top():
    from sim.cli import check_numbers
    check_numbers(build_parser().parse_args(["--speed", "1000", "--duration", "0.1"]))


def test_help_documents_the_exit_codes(capsys):
    with pytest.raises(SystemExit):
        main(["--help"])
    text = capsys.readouterr().out
    epilog = text[text.index("exit codes:"):]
    assert [line.split()[0] for line in epilog.splitlines()[1:] if line[:3].strip().isdigit()] == ["0", "1", "2"]
    assert "disturbed" in epilog
