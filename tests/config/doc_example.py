"""Runs the ask-tell example of docs/config.md as written: the yaml block becomes toy.yaml, the
python block runs with ALIGND pointing at the built binary, and its printed best must be near the
optimum of the toy problem (x1 = 0.3, x2 = -0.2, fitness 0)."""
import os, re, subprocess, sys, tempfile

alignd, doc = sys.argv[1], sys.argv[2]
text = open(doc).read()
yaml = re.search(r"```yaml\n(# toy.yaml\n.*?)```", text, re.S).group(1)
script = re.search(r"```python\n(.*?)```", text, re.S).group(1)
assert len(script.strip().splitlines()) <= 22, "the documented driver should stay about 20 lines"
with tempfile.TemporaryDirectory() as d:
    open(os.path.join(d, "toy.yaml"), "w").write(yaml)
    open(os.path.join(d, "driver.py"), "w").write(script)
    out = subprocess.run([sys.executable, "driver.py"], cwd=d, env=dict(os.environ, ALIGND=alignd),
                         capture_output=True, text=True, timeout=240)
print(out.stdout, out.stderr)
assert out.returncode == 0, "driver failed"
m = re.search(r"fitness (\S+)", out.stdout)
assert m and float(m.group(1)) > -0.05, "best fitness not near the optimum 0"
