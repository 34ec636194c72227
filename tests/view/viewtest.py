"""Shared pieces of the `scanvdb view` tests: start and stop the server, fetch over HTTP on
127.0.0.1, decode PNG frames (tests/support/pngread.py, shared with the shell tests). Standard
library only."""

import http.client
import os
import select
import signal
import subprocess
import sys
import time
import urllib.parse

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "support"))
from pngread import read_png  # noqa: E402,F401  (the viewer tests import it from here)


def fail(msg):
    print("FAIL: " + msg, file=sys.stderr)
    sys.exit(1)


class Viewer:
    """A running `scanvdb view`; its URL line is read with a bounded wait."""

    def __init__(self, exe, args, cwd=None, timeout=120, host_ok=("127.0.0.1",), env=None):
        """env: variables added to this process's environment for the viewer."""
        self.proc = subprocess.Popen([os.path.abspath(exe), "view"] + args, stdout=subprocess.PIPE,
                                     stderr=subprocess.PIPE, cwd=cwd,
                                     env=dict(os.environ, **env) if env else None)
        line = b""
        deadline = time.time() + timeout
        while not line.endswith(b"\n"):
            left = deadline - time.time()
            if left <= 0 or self.proc.poll() is not None:
                err = self.proc.stderr.read().decode(errors="replace") if self.proc.poll() is not None else ""
                self.proc.kill()
                fail("scanvdb view printed no URL line (stderr: %s)" % err.strip())
            r, _, _ = select.select([self.proc.stdout], [], [], min(left, 1.0))
            if r:
                c = os.read(self.proc.stdout.fileno(), 1)
                if not c:
                    continue
                line += c
        self.line = line.decode().strip()
        prefix = "scanvdb view: "
        if not self.line.startswith(prefix):
            fail("unexpected first line %r" % self.line)
        self.url = self.line[len(prefix):]
        u = urllib.parse.urlsplit(self.url)
        self.host, self.port = u.hostname, u.port
        self.token = urllib.parse.parse_qs(u.query)["token"][0]
        if self.host not in host_ok:
            fail("view listens on %s, not %s" % (self.host, " or ".join(host_ok)))

    def get(self, path, params=None, token=True, host=None, timeout=120):
        """GET path?params; returns (status, headers dict, body bytes)."""
        q = list(params.items()) if isinstance(params, dict) else list(params or [])
        if token is True:
            q.append(("token", self.token))
        elif token:
            q.append(("token", token))
        full = path + ("?" + urllib.parse.urlencode(q) if q else "")
        conn = http.client.HTTPConnection("127.0.0.1", self.port, timeout=timeout)
        headers = {"Host": host} if host else {}
        conn.request("GET", full, headers=headers)
        res = conn.getresponse()
        body = res.read()
        h = {k.lower(): v for k, v in res.getheaders()}
        conn.close()
        return res.status, h, body

    def stop(self, timeout=20):
        """SIGTERM; returns the exit code (fails on a hang)."""
        if self.proc.poll() is None:
            self.proc.send_signal(signal.SIGTERM)
        try:
            return self.proc.wait(timeout=timeout)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            fail("scanvdb view did not stop within %d s of SIGTERM" % timeout)


def lit_pixels(png):
    """The (x, y) of pixels whose colour is not black."""
    w, h, ch, rows = read_png(png)
    out = []
    for y, row in enumerate(rows):
        for x in range(w):
            if any(row[x * ch + c] for c in range(min(ch, 3))):
                out.append((x, y))
    return out
