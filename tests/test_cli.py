from drake_prosthesis import cli


def test_help_lists_commands(capsys):
    parser = cli.build_parser()
    text = parser.format_help()
    assert "drake-prosthesis" in text


def test_meshcat_of_simulate_listens_on_loopback_only():
    from pydrake.geometry import Meshcat, MeshcatParams

    from drake_prosthesis.study.loopback import is_loopback, listening_sockets

    args = cli.build_parser().parse_args(["simulate", "--meshcat"])
    meshcat = Meshcat(MeshcatParams(host=args.meshcat_host))  # as `simulate --meshcat` starts it
    ours = [addr for addr, port in listening_sockets() if port == meshcat.port()]
    assert ours and all(is_loopback(a) for a in ours), ours
    del meshcat
