"""web/vocabulary.js is the one generated from hand_teleop_common.vocabulary, and the page's mode
buttons publish exactly its system modes."""

import os
import re

from hand_teleop_common import vocabulary

WEB = os.path.join(os.path.dirname(os.path.abspath(__file__)), '..', '..', 'web')


def test_committed_vocabulary_js_is_current():
    with open(os.path.join(WEB, 'vocabulary.js'), encoding='utf-8') as f:
        committed = f.read()
    assert committed == vocabulary.js_module(), (
        'regenerate: python3 -m hand_teleop_common.vocabulary --js > src/hand_teleop_console/web/vocabulary.js'
    )


def test_mode_buttons_are_the_system_modes():
    with open(os.path.join(WEB, 'index.html'), encoding='utf-8') as f:
        html = f.read()
    modes = re.findall(r'<button[^>]*class="mode"[^>]*data-mode="([^"]+)"', html)
    assert tuple(modes) == vocabulary.SYSTEM_MODES


def test_no_web_module_redefines_the_vocabulary():
    for name in sorted(os.listdir(WEB)):
        if name.endswith('.js') and name != 'vocabulary.js':
            with open(os.path.join(WEB, name), encoding='utf-8') as f:
                js = f.read()
            for export, _ in vocabulary.JS_EXPORTS:
                assert not re.search(r'\b(const|let|var)\s+%s\b' % export, js), (name, export)
