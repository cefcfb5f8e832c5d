"""README's deploy section and docs/DEPLOYMENT.md agree word for word on the commands; the files those
commands name are shipped in the workspace."""
import os
import re

HERE = os.path.dirname(os.path.abspath(__file__))
WS = os.path.normpath(os.path.join(HERE, "..", "..", "..", ".."))


def _read(*parts):
    with open(os.path.join(WS, *parts)) as f:
        return f.read()


def _commands(markdown):
    """Every line of every ```bash block."""
    return [line for block in re.findall(r"```bash\n(.*?)```", markdown, re.S) for line in block.splitlines()
            if line.strip()]


def _readme_deploy():
    readme = _read("README.md")
    start = readme.index("## Deploying on real robots")
    end = readme.find("\n## ", start + 5)
    return readme[start:end if end > 0 else len(readme)]


def test_readme_deploy_commands_are_deployments_word_for_word():
    readme, deployment = _commands(_readme_deploy()), _commands(_read("docs", "DEPLOYMENT.md"))
    assert len(readme) >= 12
    missing = [line for line in readme if line not in deployment]
    assert not missing, missing


def test_the_files_the_commands_name_exist():
    commands = "\n".join(_commands(_read("docs", "DEPLOYMENT.md")))
    for path in ("rosdep/agv_ws.yaml", "src/agv_bringup/config/udev/99-agv.rules",
                 "src/rotating_platform_arduino/firmware/Makefile"):
        assert path.split("/")[-1] in commands or path.endswith("Makefile")
        assert os.path.isfile(os.path.join(WS, path)), path
    rules = _read("src", "agv_bringup", "config", "udev", "99-agv.rules")
    assert 'SYMLINK+="agv_platform"' in rules and 'SYMLINK+="agv_base"' in rules
    assert "serial_port:=/dev/agv_platform" in commands and "PORT=/dev/agv_platform" in commands
    for tool in ("start", "stop"):
        assert "rosrun agv_bringup %s" % tool in commands
        assert os.access(os.path.join(WS, "src", "agv_bringup", "nodes", tool), os.X_OK)
