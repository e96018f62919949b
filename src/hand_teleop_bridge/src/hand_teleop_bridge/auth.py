"""Optional shared-secret authentication for the `auth` op (no ROS import).

Shaped like rosauth's: the client sends mac, client, dest, rand, t, level, end, where
mac = hex(sha512(secret + client + dest + rand + str(t) + level + str(end))); t and end are
seconds since the epoch (numbers). The request is valid if the mac matches, |now - t| is at most
max_skew seconds and now < end.
"""

import hashlib
import hmac

FIELDS = ('mac', 'client', 'dest', 'rand', 't', 'level', 'end')


def make_mac(secret, client, dest, rand, t, level, end):
    text = f'{secret}{client}{dest}{rand}{t}{level}{end}'
    return hashlib.sha512(text.encode('utf-8')).hexdigest()


def check(msg, secret, now, max_skew=30.0):
    """Returns None if the auth op is valid, else a text saying why not."""
    for f in FIELDS:
        if f not in msg:
            return f'auth: expected a {f} field but none was found'
    for f in ('mac', 'client', 'dest', 'rand', 'level'):
        if not isinstance(msg[f], str):
            return f'auth: field {f} must be a string'
    for f in ('t', 'end'):
        if isinstance(msg[f], bool) or not isinstance(msg[f], (int, float)):
            return f'auth: field {f} must be a number (s since the epoch)'
    expected = make_mac(secret, msg['client'], msg['dest'], msg['rand'], msg['t'], msg['level'], msg['end'])
    if not hmac.compare_digest(expected, msg['mac'].lower()):
        return 'auth: mac does not match'
    if abs(now - msg['t']) > max_skew:
        return f'auth: t is more than {max_skew} s away from the server clock'
    if now >= msg['end']:
        return 'auth: request has expired (end is in the past)'
    return None
