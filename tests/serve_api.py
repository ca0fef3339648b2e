"""`ribbonlap serve` over real HTTP with hostile requests: malformed JSON, huge and chunked bodies, unknown
paths, path traversal, bad values, bad Host and Origin headers, wrong content types and methods, garbage
request lines, oversized headers and URLs, more connections than the limit, deep JSON nesting, concurrent
clients; the server must answer 4xx with a JSON error (or close the connection), never crash, keep its
state, and exit 0 on SIGTERM (under ASan: no leak, no error).

usage: serve_api.py RIBBONLAP SOURCE_DIR WORK_DIR"""
import http.client
import json
import os
import socket
import sys
import threading
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from serve_common import Checks, Server, mugello_ribbon  # noqa: E402


def request(port, method, path, body=None, headers=None, timeout=60):
    """One request on a fresh connection: (status, headers dict, body bytes)."""
    c = http.client.HTTPConnection("127.0.0.1", port, timeout=timeout)
    h = {"Content-Type": "application/json"} if body is not None else {}
    h.update(headers or {})
    c.request(method, path, body=body, headers=h)
    r = c.getresponse()
    data = r.read()
    out = (r.status, {k.lower(): v for k, v in r.getheaders()}, data)
    c.close()
    return out


def raw(port, data, timeout=20):
    """Send raw bytes, read until the server closes or times out: the bytes received."""
    s = socket.create_connection(("127.0.0.1", port), timeout=timeout)
    got = b""
    try:
        s.sendall(data)
        while True:
            chunk = s.recv(65536)
            if not chunk:
                break
            got += chunk
    except (socket.timeout, ConnectionResetError, BrokenPipeError):
        pass
    finally:
        s.close()
    return got


def status_of(reply):
    try:
        return int(reply.split(b" ", 2)[1])
    except (IndexError, ValueError):
        return 0


def json_error(t, status, body, expect_status, what):
    t.check(status == expect_status, f"{what}: status {status}, expected {expect_status}")
    try:
        j = json.loads(body)
        t.check("error" in j, f"{what}: a JSON error, got {body[:200]!r}")
        return j
    except ValueError:
        t.check(False, f"{what}: a JSON body, got {body[:200]!r}")
        return {}


def cli_errors(t, rbl, road, vehicle, port):
    """Bad command lines: exit 2 and one line on stderr naming what was wrong."""
    import subprocess
    for args, text in [([], "missing --road"), (["--road", road], "missing --vehicle"),
                       (["--road", road, "--vehicle", vehicle, "--jerk", "max"], "--jerk max"),
                       (["--road", road, "--vehicle", vehicle, "--port", "70000"], "--port 70000"),
                       (["--road", road, "--vehicle", vehicle, "--port", "80.5"], "--port 80.5"),
                       (["--road", road, "--vehicle", vehicle, "--host", "localhost.example"], "--host"),
                       (["--road", road, "--vehicle", vehicle, "--sectors", "100"], "--sectors 100"),
                       (["--road", road, "--vehicle", vehicle, "--sectors", "3000,1000"], "--sectors"),
                       (["--road", road, "--vehicle", vehicle, "--label", "a", "--label", "b"], "--label"),
                       (["--road", "/nonexistent.csv", "--vehicle", vehicle], "/nonexistent.csv"),
                       (["--road", road, "--vehicle", vehicle, "--path", "/nonexistent_line.csv"], "nonexistent_line"),
                       (["--road", road, "--vehicle", vehicle, "--port", str(port)], f":{port}"),
                       (["--road", road, "--vehicle", vehicle, "--bogus"], "--bogus")]:
        r = subprocess.run([rbl, "serve", *args], capture_output=True, text=True, timeout=300)
        lines = r.stderr.strip().splitlines()
        t.check(r.returncode == 2 and len(lines) == 1 and text in lines[0],
                f"serve {' '.join(args[-2:])}: exit {r.returncode}, stderr {r.stderr.strip()[:200]!r}, expected {text!r}")


def main():
    rbl, source_dir, work = sys.argv[1:4]
    os.makedirs(work, exist_ok=True)
    road3d, road2d = mugello_ribbon(rbl, source_dir, work)
    vehicle = os.path.join(source_dir, "examples", "vehicles", "supersport.yaml")
    t = Checks()
    srv = Server(rbl, ["--road", road3d, "--road", road2d, "--vehicle", vehicle, "--log"],
                 os.path.join(work, "serve_api.log"))
    p = srv.port
    try:
        # the command line's errors (the last one: the port this server holds)
        cli_errors(t, rbl, road3d, vehicle, p)
        # the page and the API answer
        st, h, body = request(p, "GET", "/")
        t.check(st == 200 and h.get("content-type", "").startswith("text/html"), f"GET / {st} {h}")
        t.check("default-src 'self'" in h.get("content-security-policy", ""), "a CSP that forbids the network")
        t.check(h.get("x-content-type-options") == "nosniff", "nosniff")
        st, h, body = request(p, "GET", "/api/lap")
        lap0 = json.loads(body)
        t.check(st == 200 and lap0["integrator"] == "grid" and lap0["count"] > 5000, "GET /api/lap")
        rev0 = lap0["revision"]

        # malformed JSON and wrong structure: 400
        for bad in [b"{", b"", b"null", b"[]", b"{\"params\": {\"chassis.mass\": }}", b"\xff\xfe{}",
                    b"{\"jerk\": \"\xc3\x28\"}", b"{\"a\":1} trailing", b"{\"params\": {\"chassis.mass\": NaN}}",
                    b"[" * 30000 + b"]" * 30000]:
            st, _, body = request(p, "POST", "/api/lap", bad)
            json_error(t, st, body, 400, f"POST {bad[:40]!r}")
        # bad values: 422, naming the field
        for bad, field in [({"params": {"chassis.mass": -5}}, "chassis.mass"),
                           ({"params": {"tyres.mu_y": 9}}, "tyres.mu_y"),
                           ({"jerk": "extreme"}, "jerk"), ({"road": 7}, "road"),
                           ({"drag": {"s": 1e9, "n": 0}}, "s"), ({"drag": {"s": 100, "n": -1e6}}, "n")]:
            st, _, body = request(p, "POST", "/api/lap", json.dumps(bad))
            j = json_error(t, st, body, 422, f"POST {bad}")
            t.check(j.get("field") == field, f"{bad}: field {j.get('field')!r}, expected {field!r}")
        st, _, body = request(p, "POST", "/api/lap", json.dumps({"params": {"chassis.mass": 1e308}}))
        json_error(t, st, body, 422, "mass 1e308")

        # content type, method, paths
        st, _, body = request(p, "POST", "/api/lap", b"{}", {"Content-Type": "text/plain"})
        json_error(t, st, body, 415, "text/plain body")
        st, _, body = request(p, "POST", "/api/lap", b"{}", {"Content-Type": "application/x-www-form-urlencoded"})
        json_error(t, st, body, 415, "form body")
        for method in ["PUT", "DELETE", "PATCH"]:
            st, h, body = request(p, method, "/api/lap", b"{}")
            json_error(t, st, body, 405, f"{method} /api/lap")
            t.check("POST" in h.get("allow", ""), f"{method}: Allow header {h.get('allow')!r}")
        for path in ["/nothing", "/api/nothing", "/../../../../etc/passwd", "/%2e%2e/%2e%2e/etc/passwd",
                     "/..%2f..%2fetc%2fpasswd", "//etc/passwd", "/web/index.html", "/index.html%00.js",
                     "/sim/web/app.js", "/api/../index.html", "/./index.html", "/app.js/../../CMakeLists.txt",
                     "/%00", "/api/line.csv/../../x"]:
            st, _, body = request(p, "GET", path)
            json_error(t, st, body, 404, f"GET {path}")
            t.check(b"root:" not in body, f"GET {path}: no file content")
        st, _, body = request(p, "GET", "/index.html?../../etc/passwd")
        t.check(st == 200 and b"<!doctype html>" in body, "a query string does not change the file")

        # Host and Origin: DNS rebinding and cross-site requests
        st, _, body = request(p, "GET", "/api/state", headers={"Host": "evil.example:%d" % p})
        json_error(t, st, body, 421, "foreign Host")
        st, _, body = request(p, "GET", "/api/state", headers={"Host": "127.0.0.1:1"})
        json_error(t, st, body, 421, "other port in Host")
        st, _, body = request(p, "POST", "/api/lap", b"{}", {"Origin": "http://evil.example"})
        json_error(t, st, body, 403, "foreign Origin")
        st, _, body = request(p, "POST", "/api/lap", b"{\"jerk\": \"long\"}", {"Origin": f"http://localhost:{p}"})
        t.check(st == 200, f"own Origin: {st}")

        # bodies: too large by Content-Length (answered before the body), a chunked stream past the limit
        st, _, body = request(p, "POST", "/api/lap", b"{" + b" " * 70000 + b"}")
        json_error(t, st, body, 413, "70 kB body")
        reply = raw(p, b"POST /api/lap HTTP/1.1\r\nHost: 127.0.0.1:%d\r\nContent-Type: application/json\r\n"
                       b"Content-Length: 10000000000\r\n\r\n{" % p)
        t.check(status_of(reply) == 413 and b"\"error\"" in reply, f"10 GB Content-Length: {reply[:120]!r}")
        chunk = b"%x\r\n%s\r\n" % (8192, b" " * 8192)
        reply = raw(p, b"POST /api/lap HTTP/1.1\r\nHost: 127.0.0.1:%d\r\nContent-Type: application/json\r\n"
                       b"Transfer-Encoding: chunked\r\n\r\n" % p + chunk * 40)
        t.check(status_of(reply) in (0, 400, 413), f"chunked 320 kB: closed or 4xx, got {reply[:80]!r}")
        # garbage, oversized headers and URL, a slow partial request
        for data, what in [(b"GARBAGE\r\n\r\n", "garbage request line"),
                           (b"\x00\x01\x02\xff" * 100 + b"\r\n\r\n", "binary junk"),
                           (b"GET /api/lap HTTP/1.1\r\nHost: 127.0.0.1\r\nX-Big: " + b"a" * 60000 + b"\r\n\r\n",
                            "60 kB header"),
                           (b"GET /" + b"a" * 60000 + b" HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n", "60 kB URL"),
                           (b"GET /api/lap HTTP/9.9\r\n\r\n", "HTTP/9.9")]:
            reply = raw(p, data)
            t.check(status_of(reply) == 0 or 400 <= status_of(reply) < 600, f"{what}: {reply[:80]!r}")
            t.check(srv.alive(), f"{what}: the server is alive")

        # more connections than the limit (32): the extra ones are refused or closed, then all is well
        socks = []
        for _ in range(48):
            try:
                socks.append(socket.create_connection(("127.0.0.1", p), timeout=5))
            except OSError:
                pass
        time.sleep(0.5)
        for s in socks:
            s.close()
        time.sleep(0.5)
        st, _, _ = request(p, "GET", "/api/state")
        t.check(st == 200, f"after 48 idle connections: {st}")

        # concurrent clients: every answer complete, revisions one per accepted change
        st, _, body = request(p, "GET", "/api/state")
        rev_before = json.loads(body)["revision"]
        results = []

        def client(k):
            for i in range(6):
                mass = 250 + k + 0.1 * i
                try:
                    s, _, b = request(p, "POST", "/api/lap", json.dumps({"params": {"chassis.mass": mass}}))
                    results.append((s, json.loads(b).get("lap_time_s")))
                except (OSError, ValueError, http.client.HTTPException) as e:
                    results.append((0, repr(e)))

        threads = [threading.Thread(target=client, args=(k,)) for k in range(6)]
        for th in threads:
            th.start()
        for th in threads:
            th.join()
        t.check(all(s == 200 for s, _ in results) and len(results) == 36, f"concurrent posts: {results[:3]}")
        st, _, body = request(p, "GET", "/api/state")
        t.check(json.loads(body)["revision"] == rev_before + 36, "one revision per accepted change")

        # the state is intact: back to the file's mass, the first lap's time
        st, _, body = request(p, "POST", "/api/lap", json.dumps({"params": {"chassis.mass": 255}}))
        t.check(st == 200 and json.loads(body)["lap_time_s"] == lap0["lap_time_s"],
                "the first lap again after all that")
        t.check(json.loads(body)["revision"] > rev0, "revisions only grow")
        # the optimiser: one at a time
        st, _, body = request(p, "POST", "/api/optimize", json.dumps({"max_iterations": 1, "init": "current"}))
        t.check(st == 202, f"optimiser start: {st} {body[:100]!r}")
        st2, _, body2 = request(p, "POST", "/api/optimize", b"{}")
        # (409 while the first runs; 202 only if it had already finished)
        t.check(st2 in (409, 202), f"second start: {st2}")
        for _ in range(600):
            s = json.loads(request(p, "GET", "/api/optimize")[2])["state"]
            if s != "running":
                break
            time.sleep(0.2)
        t.check(s == "done", f"optimiser finished: {s}")
    finally:
        t.check(srv.alive(), "the server survived every request")
        rc = srv.stop()
        t.check(rc == 0, f"exit code {rc} on SIGTERM (see {srv.log.name})")
    return t.finish()


if __name__ == "__main__":
    sys.exit(main())
