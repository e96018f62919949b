"""Static HTTP server of the operator console (stdlib only, no ROS import).

Serves exactly: the files under web/ ("/" = index.html), the page configuration at /config.json,
and the npm files the page needs under /vendor/ (an explicit map onto node_modules, see
VENDOR_FILES; nothing else of node_modules is reachable). GET and HEAD only; no directory
listings; any path with '..', '.', hidden or odd segments is refused (403) before the file system
is touched, and a resolved path must still lie inside its root (symlinks cannot lead out).
"""

import http.server
import json
import os
import re
import threading
import urllib.parse

MIME_TYPES = {
    '.html': 'text/html; charset=utf-8',
    '.js': 'application/javascript; charset=utf-8',
    '.mjs': 'application/javascript; charset=utf-8',
    '.css': 'text/css; charset=utf-8',
    '.json': 'application/json',
    '.png': 'image/png',
    '.jpg': 'image/jpeg',
    '.svg': 'image/svg+xml',
    '.ico': 'image/x-icon',
    '.txt': 'text/plain; charset=utf-8',
}

# URL path under /vendor/ -> path under node_modules. The import map in web/index.html maps the
# bare specifiers ('three', 'three/examples/jsm/...', 'urdf-loader') onto these URLs; relative
# imports inside the packages ('./three.core.js', '../loaders/TGALoader.js') resolve within them.
VENDOR_FILES = {
    'roslib/roslib.min.js': 'roslib/build/roslib.min.js',
    'three/three.module.js': 'three/build/three.module.js',
    'three/three.core.js': 'three/build/three.core.js',
    'three/addons/controls/OrbitControls.js': 'three/examples/jsm/controls/OrbitControls.js',
    'three/addons/loaders/STLLoader.js': 'three/examples/jsm/loaders/STLLoader.js',
    'three/addons/loaders/ColladaLoader.js': 'three/examples/jsm/loaders/ColladaLoader.js',
    'three/addons/loaders/TGALoader.js': 'three/examples/jsm/loaders/TGALoader.js',
    'three/addons/loaders/collada/ColladaParser.js': 'three/examples/jsm/loaders/collada/ColladaParser.js',
    'three/addons/loaders/collada/ColladaComposer.js': 'three/examples/jsm/loaders/collada/ColladaComposer.js',
    'urdf-loader/URDFLoader.js': 'urdf-loader/src/URDFLoader.js',
    'urdf-loader/URDFClasses.js': 'urdf-loader/src/URDFClasses.js',
}

_SEGMENT = re.compile(r'^[A-Za-z0-9_][A-Za-z0-9_.-]*$')


def missing_vendor_files(node_modules):
    """VENDOR_FILES entries absent under node_modules (npm ci not run?)."""
    return sorted(v for v in VENDOR_FILES.values() if not os.path.isfile(os.path.join(node_modules, v)))


def _inside(root, rel):
    """Real path of root/rel if it is a regular file inside root, else None."""
    root = os.path.realpath(root)
    path = os.path.realpath(os.path.join(root, rel))
    if not path.startswith(root + os.sep) or not os.path.isfile(path):
        return None
    return path


class ConsoleHandler(http.server.BaseHTTPRequestHandler):
    server_version = 'hand_teleop_console'
    protocol_version = 'HTTP/1.1'

    def do_GET(self):
        self._serve(body=True)

    def do_HEAD(self):
        self._serve(body=False)

    def _serve(self, body):
        try:
            status, ctype, data = self.server.console.resolve(self.path)
        except Exception as e:  # never let a request kill the server thread quietly
            self.server.console.log('error', f'console HTTP: {self.path!r}: {e!r}')
            status, ctype, data = 500, MIME_TYPES['.txt'], b'internal error\n'
        self.send_response(status)
        self.send_header('Content-Type', ctype)
        self.send_header('Content-Length', str(len(data)))
        self.send_header('Cache-Control', 'no-cache')
        self.send_header('X-Content-Type-Options', 'nosniff')
        self.end_headers()
        if body:
            self.wfile.write(data)

    def log_message(self, fmt, *args):
        self.server.console.log('debug', 'console HTTP %s: %s' % (self.address_string(), fmt % args))


class _Server(http.server.ThreadingHTTPServer):
    daemon_threads = True
    allow_reuse_address = True


class ConsoleServer:
    """The console's HTTP server on (address, port); start() returns the bound port."""

    def __init__(self, web_root, node_modules, page_config, address='127.0.0.1', port=8080, log=None):
        self.web_root = web_root
        self.node_modules = node_modules
        self.config_json = json.dumps(page_config, indent=1).encode()
        self.address, self.port = address, port
        self.log = log or (lambda level, text: None)
        self._httpd = None
        self._thread = None

    def resolve(self, raw_path):
        """(status, content type, body) for a request path (pure: no socket involved)."""
        path = urllib.parse.unquote(urllib.parse.urlsplit(raw_path).path)
        if path == '/':
            path = '/index.html'
        if path == '/config.json':
            return 200, MIME_TYPES['.json'], self.config_json
        segments = path.split('/')[1:]
        if not path.startswith('/') or not segments or not all(_SEGMENT.match(s) for s in segments):
            return self._error(403, 'forbidden')
        rel = '/'.join(segments)
        if segments[0] == 'vendor':
            target = VENDOR_FILES.get('/'.join(segments[1:]))
            root = self.node_modules
        else:
            target, root = rel, self.web_root
        ext = os.path.splitext(rel)[1].lower()
        file_path = _inside(root, target) if target and ext in MIME_TYPES else None
        if file_path is None:
            return self._error(404, 'not found')
        with open(file_path, 'rb') as f:
            return 200, MIME_TYPES[ext], f.read()

    @staticmethod
    def _error(status, text):
        return status, MIME_TYPES['.txt'], (text + '\n').encode()

    def start(self):
        self._httpd = _Server((self.address, self.port), ConsoleHandler)
        self._httpd.console = self
        self._thread = threading.Thread(target=self._httpd.serve_forever, name='console_http', daemon=True)
        self._thread.start()
        return self._httpd.server_address[1]

    def stop(self):
        if self._httpd is not None:
            self._httpd.shutdown()
            self._httpd.server_close()
            self._httpd = None
