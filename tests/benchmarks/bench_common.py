"""Helpers the benchmark scripts share (imported by name: the scripts' folder is on sys.path)."""
import subprocess
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]


def status_mib(key):
    """A line of /proc/self/status in MiB: VmRSS (now) or VmHWM (peak of this program image;
    ru_maxrss would include the RSS of the parent at fork time, which the kernel carries over)."""
    with open("/proc/self/status") as status:
        for line in status:
            if line.startswith(key + ":"):
                return int(line.split()[1]) / 1024.0
    return -1.0


def git_commit():
    """Short hash of HEAD, or '' without git."""
    try:
        return subprocess.run(["git", "-C", str(REPO), "rev-parse", "--short", "HEAD"],
                              capture_output=True, text=True).stdout.strip()
    except OSError:
        return ""
