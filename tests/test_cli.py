from drake_prosthesis import cli


def test_help_lists_commands(capsys):
    parser = cli.build_parser()
    text = parser.format_help()
    assert "drake-prosthesis" in text
