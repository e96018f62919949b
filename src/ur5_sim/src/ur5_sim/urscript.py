"""URScript subset interpreter for the simulated UR controller (pure, no ROS, no sockets).

What clients send (reference ur_controller.md §2.1, §3): one-line statements such as
`speedj([...], a, t)` / `stopj(a)`, or multi-line programs `def name(): <body> end` whose body is a
sequence of those statements. Supported statements (positional or named arguments):

    speedj(qd, a, t)        also t_min= (3.x name); t omitted or <= 0: return when speed reached
    stopj(a)
    servoj(q, a, v, t, lookahead_time, gain)     a, v unused (as on the controller)
    movej(q, a, v, t, r)    r (blend radius) accepted and ignored
    sleep(t), sync()

Anything else (unknown function, wrong argument count/type, bad literal, out-of-range value,
unterminated `def`) makes the whole program rejected with `ScriptError`, like a compile error:
the running program is left alone and nothing new moves.

`ScriptFramer` splits the TCP byte stream into programs (a `def`/`sec` line in column 0 opens a
program closed by `end` in column 0; any other complete line is a one-line program).
`ScriptExecutor` runs the current program against a `JointController`: a new program replaces the
running one; when the program ends the arm brakes to rest with the last commanded acceleration.
"""

import math
import re
import threading

import numpy as np

DEFAULT_A = 1.4  # rad/s^2, movej/stopj defaults of the script manual
DEFAULT_V = 1.05  # rad/s
MAX_PROGRAM_BYTES = 65536
MAX_ACCELERATION = 1000.0  # rad/s^2, sanity bound for a


class ScriptError(ValueError):
    """The script was rejected (compile error); the message says why."""


# ---------------------------------------------------------------- tokenizer / parser
_TOKEN = re.compile(
    r'\s*(?:(?P<num>[0-9]+\.?[0-9]*(?:[eE][+-]?[0-9]+)?|\.[0-9]+(?:[eE][+-]?[0-9]+)?)'
    r'|(?P<name>[A-Za-z_][A-Za-z_0-9]*)|(?P<op>[()\[\],=+\-]))'
)

_SIGNATURES = {
    # name: (parameter names, number of required parameters, defaults)
    'speedj': (('qd', 'a', 't'), 2, {'t': None}),
    'stopj': (('a',), 1, {}),
    'servoj': (
        ('q', 'a', 'v', 't', 'lookahead_time', 'gain'),
        1,
        {'a': 0.0, 'v': 0.0, 't': 0.008, 'lookahead_time': 0.1, 'gain': 300.0},
    ),
    'movej': (('q', 'a', 'v', 't', 'r'), 1, {'a': DEFAULT_A, 'v': DEFAULT_V, 't': 0.0, 'r': 0.0}),
    'sleep': (('t',), 1, {}),
    'sync': ((), 0, {}),
}
_VECTOR_ARGS = {'qd', 'q'}
_ALIASES = {'speedj': {'t_min': 't'}}


def _tokenize(text):
    pos, out = 0, []
    text = text.rstrip()
    while pos < len(text):
        m = _TOKEN.match(text, pos)
        if not m or m.end() == pos:
            raise ScriptError(f'unexpected character {text[pos : pos + 1]!r} at column {pos + 1}')
        pos = m.end()
        kind = m.lastgroup
        out.append((kind, m.group(kind)))
    return out


class _Parser:
    def __init__(self, tokens):
        self.t = tokens
        self.i = 0

    def peek(self):
        return self.t[self.i] if self.i < len(self.t) else (None, None)

    def take(self, value=None):
        tok = self.peek()
        if tok[0] is None or (value is not None and tok[1] != value):
            raise ScriptError(f'expected {value!r}, got {tok[1]!r}')
        self.i += 1
        return tok

    def number(self):
        sign = 1.0
        while self.peek()[1] in ('-', '+'):
            if self.take()[1] == '-':
                sign = -sign
        kind, val = self.peek()
        if kind == 'num':
            self.i += 1
            x = float(val)
            if not math.isfinite(x):
                raise ScriptError(f'number out of range: {val}')
            return sign * x
        if kind == 'name' and val == 'pi':
            self.i += 1
            return sign * math.pi
        raise ScriptError(f'expected a number, got {val!r}')

    def value(self):
        if self.peek()[1] == '[':
            self.take('[')
            vals = []
            if self.peek()[1] != ']':
                vals.append(self.number())
                while self.peek()[1] == ',':
                    self.take(',')
                    vals.append(self.number())
            self.take(']')
            return vals
        return self.number()

    def call(self):
        kind, name = self.take()
        if kind != 'name':
            raise ScriptError(f'expected a statement, got {name!r}')
        if name not in _SIGNATURES:
            raise ScriptError(f'unknown function {name!r}')
        self.take('(')
        pos_args, kw_args = [], {}
        if self.peek()[1] != ')':
            while True:
                kind, val = self.peek()
                nxt = self.t[self.i + 1] if self.i + 1 < len(self.t) else (None, None)
                if kind == 'name' and nxt[1] == '=':
                    self.i += 2
                    key = _ALIASES.get(name, {}).get(val, val)
                    if key in kw_args:
                        raise ScriptError(f'{name}: argument {val!r} given twice')
                    kw_args[key] = self.value()
                else:
                    if kw_args:
                        raise ScriptError(f'{name}: positional argument after named argument')
                    pos_args.append(self.value())
                if self.peek()[1] == ',':
                    self.take(',')
                    continue
                break
        self.take(')')
        if self.i != len(self.t):
            raise ScriptError(f'unexpected {self.peek()[1]!r} after {name}(...)')
        return _bind(name, pos_args, kw_args)


def _bind(name, pos_args, kw_args):
    params, required, defaults = _SIGNATURES[name]
    if len(pos_args) > len(params):
        raise ScriptError(f'{name}: too many arguments ({len(pos_args)} > {len(params)})')
    args = dict(zip(params, pos_args))
    for k, v in kw_args.items():
        if k not in params:
            raise ScriptError(f'{name}: unknown argument {k!r}')
        if k in args:
            raise ScriptError(f'{name}: argument {k!r} given twice')
        args[k] = v
    for k in params[:required]:
        if k not in args:
            raise ScriptError(f'{name}: missing argument {k!r}')
    for k, v in defaults.items():
        args.setdefault(k, v)
    for k, v in args.items():
        if k in _VECTOR_ARGS:
            if not isinstance(v, list) or len(v) != 6:
                raise ScriptError(f'{name}: {k} must be a list of 6 numbers')
        elif v is not None and isinstance(v, list):
            raise ScriptError(f'{name}: {k} must be a number')
    _check_ranges(name, args)
    return (name, args)


def _check_ranges(name, a):
    def positive(key, hi=MAX_ACCELERATION):
        if not (0.0 < a[key] <= hi):
            raise ScriptError(f'{name}: {key} must be in (0, {hi}], got {a[key]}')

    if name == 'speedj':
        positive('a')
    elif name == 'stopj':
        positive('a')
    elif name == 'servoj':
        if not (0.002 <= a['t'] <= 10.0):
            raise ScriptError(f'servoj: t must be in [0.002, 10] s, got {a["t"]}')
        if not (0.03 <= a['lookahead_time'] <= 0.2):
            raise ScriptError(f'servoj: lookahead_time must be in [0.03, 0.2] s, got {a["lookahead_time"]}')
        if not (100.0 <= a['gain'] <= 2000.0):
            raise ScriptError(f'servoj: gain must be in [100, 2000], got {a["gain"]}')
    elif name == 'movej':
        positive('a')
        positive('v', 100.0)
        if a['t'] < 0 or a['r'] < 0:
            raise ScriptError('movej: t and r must be >= 0')
    elif name == 'sleep':
        if not (0.0 <= a['t'] <= 3600.0):
            raise ScriptError(f'sleep: t must be in [0, 3600] s, got {a["t"]}')


def _strip_comment(line):
    i = line.find('#')
    return line if i < 0 else line[:i]


def parse_program(text):
    """Parse a one-line statement or a `def name(): ... end` program into a list of
    (function, args dict). Raises ScriptError on anything unsupported or malformed."""
    if not isinstance(text, str):
        raise ScriptError('script must be text')
    if len(text) > MAX_PROGRAM_BYTES:
        raise ScriptError('script too long')
    lines = [_strip_comment(l) for l in text.replace('\r', '').split('\n')]
    lines = [l for l in lines if l.strip()]
    if not lines:
        raise ScriptError('empty script')
    head = re.match(r'^(def|sec)\s+([A-Za-z_][A-Za-z_0-9]*)\s*\(\s*\)\s*:\s*$', lines[0])
    if head:
        if lines[-1].strip() != 'end' or len(lines) < 2:
            raise ScriptError(f'program {head.group(2)!r} has no matching end')
        body = lines[1:-1]
        if head.group(1) == 'sec' and body:
            # Secondary programs may not move the arm; nothing else is supported.
            raise ScriptError('sec programs may not contain motion commands')
    else:
        if lines[0].lstrip().startswith(('def ', 'sec ')):
            raise ScriptError(f'malformed program header {lines[0].strip()!r}')
        body = lines
    statements = []
    for n, line in enumerate(body, start=2 if head else 1):
        if line.strip() == 'end':
            raise ScriptError(f'line {n}: unexpected end')
        try:
            statements.append(_Parser(_tokenize(line.strip())).call())
        except ScriptError as e:
            raise ScriptError(f'line {n}: {e}') from None
    return statements


# ---------------------------------------------------------------- stream framing
class ScriptFramer:
    """Splits a URScript byte stream into program texts. Bytes are extended ASCII (latin-1)."""

    def __init__(self, max_bytes=MAX_PROGRAM_BYTES):
        self.max_bytes = max_bytes
        self._buf = ''
        self._program = None  # list of lines of an open def/sec block

    def feed(self, data):
        """Returns a list of ('program', text) and ('error', message) items, in stream order."""
        self._buf += data.decode('latin-1')
        out = []
        while True:
            nl = self._buf.find('\n')
            if nl < 0:
                break
            line, self._buf = self._buf[:nl], self._buf[nl + 1 :]
            line = line.rstrip('\r')
            if self._program is not None:
                self._program.append(line)
                if line.rstrip() == 'end':
                    out.append(('program', '\n'.join(self._program) + '\n'))
                    self._program = None
                elif sum(len(l) + 1 for l in self._program) > self.max_bytes:
                    self._program = None
                    out.append(('error', 'program too long (no end)'))
            elif re.match(r'^(def|sec)\s', line):
                self._program = [line]
            elif line.strip():
                out.append(('program', line + '\n'))
        if len(self._buf) > self.max_bytes:
            self._buf = ''
            self._program = None
            out.append(('error', 'line too long'))
        return out


# ---------------------------------------------------------------- execution
class ScriptExecutor:
    """Runs parsed programs on a JointController, one control step at a time.

    `submit(text)` parses and (if valid) queues the program to replace the running one at the next
    step; it returns None or the rejection message. Thread-safe for submit from I/O threads.
    """

    def __init__(self, controller):
        self.ctrl = controller
        self._lock = threading.Lock()
        self._pending = None
        self.program = None  # list of statements
        self.pc = 0
        self._elapsed = 0.0
        self._started = False
        self._brake_a = DEFAULT_A
        self.programs_accepted = 0
        self.programs_rejected = 0
        self.last_error = None
        self.last_command_time = None  # controller time when the last program was started
        self.moving_stops = 0  # stops (stopj, program end) begun while the arm was moving

    @property
    def running(self):
        return self.program is not None

    def submit(self, text):
        try:
            statements = parse_program(text)
        except ScriptError as e:
            with self._lock:
                self.programs_rejected += 1
                self.last_error = str(e)
            return str(e)
        with self._lock:
            self._pending = statements
            self.programs_accepted += 1
        return None

    def halt(self, a=None):
        """Abort the running program (e.g. reset) and brake."""
        with self._lock:
            self._pending = None
        self.program = None
        self.ctrl.stop(a or self._brake_a)

    def step(self, dt, now=None):
        """Execute one control step of dt seconds (call before JointController.step)."""
        with self._lock:
            pending, self._pending = self._pending, None
        if pending is not None:
            self.program, self.pc, self._elapsed, self._started = pending, 0, 0.0, False
            self.last_command_time = now
        while self.program is not None:
            if self.pc >= len(self.program):
                self.program = None
                self._count_stop()
                self.ctrl.stop(self._brake_a)  # program ended: brake to rest
                break
            name, args = self.program[self.pc]
            if not self._started:
                self._start(name, args)
                self._started = True
                self._elapsed = 0.0
            if self._finished(name, args):
                self.pc += 1
                self._started = False
                continue
            self._elapsed += dt
            break

    def _start(self, name, a):
        c = self.ctrl
        if name == 'speedj':
            c.speed(np.array(a['qd']), a['a'])
            self._brake_a = a['a']
        elif name == 'stopj':
            self._count_stop()
            c.stop(a['a'])
            self._brake_a = a['a']
        elif name == 'servoj':
            c.servo(np.array(a['q']), a['lookahead_time'], a['gain'])
            self._brake_a = max(self._brake_a, 10.0)
        elif name == 'movej':
            c.move(np.array(a['q']), a['a'], a['v'], a['t'])
            self._brake_a = a['a']

    def _count_stop(self):
        if not self.ctrl.at_rest and np.any(np.abs(self.ctrl.qd) > 1e-3):
            self.moving_stops += 1

    def _finished(self, name, a):
        eps = 1e-9
        if name == 'speedj':
            t = a['t']
            if t is None or t <= 0:
                return self.ctrl.speed_reached()
            return self._elapsed >= t - eps
        if name == 'stopj':
            return self.ctrl.at_rest
        if name == 'servoj':
            return self._elapsed >= a['t'] - eps
        if name == 'movej':
            return self.ctrl.move_done
        if name == 'sleep':
            return self._elapsed >= a['t'] - eps
        if name == 'sync':
            return self._elapsed > 0.0
        return True


__all__ = ['ScriptError', 'parse_program', 'ScriptFramer', 'ScriptExecutor', 'DEFAULT_A']
