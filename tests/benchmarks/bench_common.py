"""Helpers the benchmark scripts share (imported by name: the scripts' folder is on sys.path)."""
import datetime
import hashlib
import io
import json
import os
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


def native_info(plugins):
    """Hash and build time of the native module a benchmark imports (in every record)."""
    so = sorted((Path(plugins) / "optimal_tin" / "core").glob("_native*.so"))
    if not so:
        return {}
    mtime = datetime.datetime.fromtimestamp(so[0].stat().st_mtime)
    return {"native_sha1": hashlib.sha1(so[0].read_bytes()).hexdigest()[:12],
            "native_mtime": mtime.isoformat(timespec="seconds")}


class Recorder:
    """Notes, loud problems and JSON-line records carrying the run's common fields. The
    subclass sets ``notes``, ``problems``, ``count``, ``common`` and ``jsonl`` (None: print
    only)."""

    def note(self, text):
        print(f"  note: {text}", flush=True)
        self.notes.append(text)

    def problem(self, text):
        print(f"\n  !!!!!!!! {text} !!!!!!!!\n", flush=True)
        self.problems.append(text)

    def record(self, rec):
        rec = {**rec, "loadavg": round(os.getloadavg()[0], 2), **self.common}
        self.count += 1
        if self.jsonl is not None:
            self.jsonl.parent.mkdir(parents=True, exist_ok=True)
            with open(self.jsonl, "a") as f:
                f.write(json.dumps(rec) + "\n")


def save_palette_png(fig, path, dpi, max_bytes, palettes, method):
    """Save a matplotlib figure as a palette PNG, with fewer colours (``palettes``, largest
    first) until it is under ``max_bytes``. ``method``: a PIL quantize method name. Returns
    (bytes, colours, pixel size)."""
    from PIL import Image
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=dpi)
    image = Image.open(io.BytesIO(buf.getvalue())).convert("RGB")
    for colors in palettes:
        out = io.BytesIO()
        image.quantize(colors=colors, method=getattr(Image.Quantize, method)).save(
            out, format="png", optimize=True)
        if out.tell() <= max_bytes:
            break
    path.write_bytes(out.getvalue())
    return out.tell(), colors, image.size
