#!/usr/bin/env python3
"""Keep-alive idle race of `semloc serve` (docs/service.md, "Keep-alive").

16 clients (Python http.client, one keep-alive connection each) send 5
POST /query each, sleeping IDLE +- 0.03 s before every request. A request
sent just as the server closes the idle connection fails (broken pipe,
connection reset, or no answer) although the server never read it. Prints
the count of failed requests; exits 1 if any failed.

Usage: tools/service/keep_alive_idle.py [BUILD_DIR] [IDLE_SECONDS] [--keep-alive-timeout N]
e.g.   tools/service/keep_alive_idle.py build/default 2.0 --keep-alive-timeout 2   (fails)
       tools/service/keep_alive_idle.py build/default 2.0                          (10 s: passes)
"""
import http.client
import json
import random
import re
import subprocess
import sys
import tempfile
import threading
import time

args = sys.argv[1:]
extra = []
if "--keep-alive-timeout" in args:
    i = args.index("--keep-alive-timeout")
    extra = args[i:i + 2]
    del args[i:i + 2]
build = args[0] if args else "build/default"
idle = float(args[1]) if len(args) > 1 else 2.0
binary = build + "/bin/semloc"
tmp = tempfile.mkdtemp(prefix="semloc-idle")
subprocess.run([binary, "kb", "init", "--kb", tmp + "/kb.sqlite"], check=True, capture_output=True)
with open(tmp + "/err", "w") as err:
    server = subprocess.Popen([binary, "serve", "--kb", tmp + "/kb.sqlite", "--map",
                               "data/maps/mrclam.json", "--listen", "127.0.0.1:0",
                               "--allow-unauthenticated", "--particles", "200"] + extra,
                              stderr=err)
port = None
for _ in range(300):
    m = re.search(r"listening on http://127.0.0.1:(\d+)", open(tmp + "/err").read())
    if m:
        port = int(m.group(1))
        break
    time.sleep(0.1)
if port is None:
    server.kill()
    sys.exit("semloc serve did not start: " + open(tmp + "/err").read())

results = []
lock = threading.Lock()


def client(seed):
    rng = random.Random(seed)
    conn = http.client.HTTPConnection("127.0.0.1", port, timeout=10)
    for _ in range(5):
        time.sleep(idle - 0.03 + 0.06 * rng.random())
        try:
            conn.request("POST", "/query", body=json.dumps({"q": "triple(X, Y, Z)", "limit": 1}),
                         headers={"Content-Type": "application/json"})
            conn.getresponse().read()
            outcome = "ok"
        except (OSError, http.client.HTTPException) as e:
            outcome = type(e).__name__
            conn.close()
            conn = http.client.HTTPConnection("127.0.0.1", port, timeout=10)
        with lock:
            results.append(outcome)


threads = [threading.Thread(target=client, args=(k,)) for k in range(16)]
for t in threads:
    t.start()
for t in threads:
    t.join()
server.terminate()
server.wait()
failed = [r for r in results if r != "ok"]
print(json.dumps({"idle_seconds": idle, "server_options": extra, "requests": len(results),
                  "failures": len(failed), "errors": sorted(set(failed))}))
sys.exit(1 if failed else 0)
