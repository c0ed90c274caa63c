"""The set-up's deb-src entry comes from the machine's own apt sources (issue 11): same URIs, suites,
components and Signed-By as its enabled ``deb`` entries of this Debian release, in both the one-line and the
deb822 format; other releases, third-party suites, disabled stanzas and existing deb-src lines are left out.
"""

from __future__ import annotations

import os
import subprocess
from pathlib import Path

SCRIPT = Path(__file__).resolve().parents[3] / ".ci" / "install-system.sh"


def _derive(tmp_path: Path, files: dict[str, str], codename: str = "bookworm") -> list[dict[str, str]]:
    etc = tmp_path / "apt"
    (etc / "sources.list.d").mkdir(parents=True)
    for name, text in files.items():
        (etc / name).write_text(text)
    os_release = tmp_path / "os-release"
    os_release.write_text(f'ID=debian\nVERSION_CODENAME={codename}\n')
    env = dict(os.environ, FOAMCOUPLE_APT_ETC=str(etc), FOAMCOUPLE_OS_RELEASE=str(os_release))
    proc = subprocess.run(["bash", str(SCRIPT), "--print-deb-src"], capture_output=True, text=True, env=env)
    assert proc.returncode == 0, proc.stderr
    stanzas = []
    for block in filter(None, proc.stdout.strip().split("\n\n")):
        stanzas.append(dict(line.split(": ", 1) for line in block.splitlines()))
    return stanzas


def test_one_line_sources_mirror(tmp_path):
    stanzas = _derive(tmp_path, {"sources.list": (
        "# a mirror near the machine\n"
        "deb [arch=amd64 signed-by=/usr/share/keyrings/debian-archive-keyring.gpg] http://mirror.example.org/debian bookworm main contrib\n"
        "deb http://mirror.example.org/debian bookworm-updates main\n"
        "deb-src http://old.example.org/debian bookworm main\n"
        "deb http://mirror.example.org/debian trixie main\n"
        "deb https://packages.example.com/apt cloud-sdk-bookworm main\n"
    )})
    assert stanzas == [
        {"Types": "deb-src", "URIs": "http://mirror.example.org/debian", "Suites": "bookworm",
         "Components": "main contrib", "Signed-By": "/usr/share/keyrings/debian-archive-keyring.gpg"},
        {"Types": "deb-src", "URIs": "http://mirror.example.org/debian", "Suites": "bookworm-updates",
         "Components": "main"},
    ]


def test_deb822_sources_mirror(tmp_path):
    stanzas = _derive(tmp_path, {"sources.list.d/debian.sources": (
        "Types: deb\n"
        "# http://snapshot.debian.org/archive/debian/20250520T000000Z\n"
        "URIs: http://ftp.example.de/debian\n"
        "Suites: bookworm bookworm-updates\n"
        "Components: main\n"
        "Signed-By: /usr/share/keyrings/debian-archive-keyring.gpg\n"
        "\n"
        "Types: deb\n"
        "URIs: http://ftp.example.de/debian-security\n"
        "Suites: bookworm-security\n"
        "Components: main\n"
        "\n"
        "Types: deb\n"
        "URIs: http://disabled.example.org/debian\n"
        "Suites: bookworm\n"
        "Components: main\n"
        "Enabled: no\n"
        "\n"
        "Types: deb\n"
        "URIs: https://deb.nodesource.com/node_20.x\n"
        "Suites: nodistro\n"
        "Components: main\n"
    )})
    assert stanzas == [
        {"Types": "deb-src", "URIs": "http://ftp.example.de/debian", "Suites": "bookworm bookworm-updates",
         "Components": "main", "Signed-By": "/usr/share/keyrings/debian-archive-keyring.gpg"},
        {"Types": "deb-src", "URIs": "http://ftp.example.de/debian-security", "Suites": "bookworm-security",
         "Components": "main"},
    ]


def test_no_matching_entry_derives_nothing(tmp_path):
    stanzas = _derive(tmp_path, {"sources.list": "deb http://x.example.org/debian trixie main\n"
                                                 "deb-src http://x.example.org/debian bookworm main\n"})
    assert stanzas == []


def test_script_writes_no_host_of_its_own():
    assert "deb.debian.org" not in SCRIPT.read_text()
