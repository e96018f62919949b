// ESLint flat config for the operator console's browser code and the Node.js test clients.
// ESLint and its configs are devDependencies of src/hand_teleop_console (npm ci by bootstrap.sh),
// so they are resolved from there: the repository root has no node_modules.
// Run from the repository root: src/hand_teleop_console/node_modules/.bin/eslint .
const { createRequire } = require('node:module');
const path = require('node:path');

const consoleRequire = createRequire(path.join(__dirname, 'src', 'hand_teleop_console', 'package.json'));
const js = consoleRequire('@eslint/js');
const globals = consoleRequire('globals');

module.exports = [
  { ignores: ['**/node_modules/', 'build/', 'devel/', 'install/', '.venv/', '.bootstrap/'] },
  js.configs.recommended,
  {
    files: ['src/hand_teleop_console/web/**/*.js'],
    ignores: ['src/hand_teleop_console/web/vhand_worker.js'],
    languageOptions: {
      sourceType: 'module',
      globals: { ...globals.browser, ROSLIB: 'readonly' },  // roslib.min.js, a classic <script>
    },
  },
  {
    files: ['src/hand_teleop_console/web/vhand_worker.js'],  // new Worker(url): a classic worker script
    languageOptions: { sourceType: 'script', globals: globals.worker },
  },
  {
    files: ['eslint.config.js'],
    languageOptions: { sourceType: 'commonjs', globals: globals.node },
  },
  {
    files: ['**/*.mjs'],
    languageOptions: { sourceType: 'module', globals: globals.node },
  },
];
