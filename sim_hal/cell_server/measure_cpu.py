# Measures pelletcell-sim CPU (utime+stime from /proc) for 10 s idle and 10 s while a client streams
# profiles. Usage: python3 measure_cpu.py PELLETCELL_SIM CONFIG PELLETS (docs/sim-cell.md).
import os, re, socket, subprocess, sys, time
sim, config, pellets = sys.argv[1], sys.argv[2], sys.argv[3]
hz = os.sysconf('SC_CLK_TCK')
# The robot stands 100 mm lower than rsi_start so the laser line lies on the pile (sensor 340 mm
# above the floor plane z 100: floor and pellets inside the 190..290 mm range), as in a sweep.
text = open(config).read()
assert 'rsi_start: {x: 500, y: 0, z: 500' in text
config = '/tmp/pelletcell-sim-measure.yaml'
open(config, 'w').write(text.replace('rsi_start: {x: 500, y: 0, z: 500', 'rsi_start: {x: 500, y: 0, z: 400'))
p = subprocess.Popen([sim, '--config', config, '--pellets', pellets, '--seed', '1', '--modbus-listen', '127.0.0.1:0'],
                     stdout=subprocess.PIPE, stderr=open('/tmp/pelletcell-sim-measure.err', 'w'), text=True)
ready = p.stdout.readline().strip()
scanner_port = int(re.search(r'scanner=[\d.]+:(\d+)', ready).group(1))
def cpu():
    f = open(f'/proc/{p.pid}/stat').read().rsplit(')', 1)[1].split()
    return (int(f[11]) + int(f[12])) / hz
def window(seconds):
    c0, t0 = cpu(), time.monotonic()
    time.sleep(seconds)
    return (cpu() - c0) / (time.monotonic() - t0) * 100
time.sleep(1)
idle = window(10)
s = socket.create_connection(('127.0.0.1', scanner_port))
s.sendall(b'START\n')
s.settimeout(0.05)
got = 0
c0, t0 = cpu(), time.monotonic()
while time.monotonic() - t0 < 10:
    try:
        got += len(s.recv(1 << 20))
    except socket.timeout:
        pass
streaming = (cpu() - c0) / (time.monotonic() - t0) * 100
s.sendall(b'STOP\n'); s.close()
p.terminate(); p.wait()
log = open('/tmp/pelletcell-sim-measure.err').read()
last = [l for l in log.splitlines() if 'profiles captured' in l]
print(f'pellets {pellets}: idle {idle:.1f} % of a core, streaming {streaming:.1f} % of a core, '
      f'{got/10/1e6:.2f} MB/s to the client; {last[-1] if last else ""}')
