"""What the command-line tests share: the real entry point run in this process, and the one form of
a user error, ``shimmy <command>: error: <field>: <what is wrong>; <what is allowed>``."""
import re

import pytest

from analysis.cli import main

ERROR_LINE = re.compile(r"^shimmy( [a-z0-9 -]+)?: error: (\S+): .+; .+$")


class Cli:
    def __init__(self, capsys):
        self.capsys = capsys

    def __call__(self, argv):
        """(exit status, stdout, stderr) of `shimmy argv`."""
        code = main([str(a) for a in argv])
        out = self.capsys.readouterr()
        return code, out.out, out.err

    def error(self, argv) -> str:
        """The field a user error names: asserts exit 2, nothing on stdout, one stderr line in the form."""
        code, out, err = self(argv)
        assert code == 2, (code, err)
        lines = err.strip().splitlines()
        assert len(lines) == 1 and "Traceback" not in err, err
        match = ERROR_LINE.match(lines[0])
        assert match, lines[0]
        assert out == ""
        return match.group(2)


@pytest.fixture
def cli(capsys):
    return Cli(capsys)
