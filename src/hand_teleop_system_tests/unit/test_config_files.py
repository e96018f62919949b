"""Every shipped node YAML validates against its node's parameter declaration (so a node started
from the bringup never refuses to start), and docs/PARAMETERS.md matches the declarations."""

import importlib.util
import os

import pytest

from hand_teleop_common.params import ParamError, validate

WS = os.path.dirname(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))))
_spec = importlib.util.spec_from_file_location('param_docs', os.path.join(WS, 'scripts', 'param_docs.py'))
param_docs = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(param_docs)
DECLARATIONS = param_docs.declarations()


@pytest.mark.parametrize('node,yaml_paths,specs', DECLARATIONS, ids=[d[0] for d in DECLARATIONS])
def test_shipped_yaml_validates(node, yaml_paths, specs):
    validate(specs, param_docs.load(yaml_paths))


@pytest.mark.parametrize('node,yaml_paths,specs', DECLARATIONS, ids=[d[0] for d in DECLARATIONS])
def test_every_declared_parameter_is_in_the_yaml(node, yaml_paths, specs):
    missing = {p.name for p in specs} - set(param_docs.load(yaml_paths))
    assert not missing, f'{yaml_paths} do not document {sorted(missing)}'


def test_a_typo_is_refused():
    node, yaml_paths, specs = DECLARATIONS[0]
    raw = param_docs.load(yaml_paths)
    raw['no_such_parameter'] = 1
    with pytest.raises(ParamError, match='no_such_parameter'):
        validate(specs, raw)


def test_parameter_document_is_current():
    with open(param_docs.DOC) as f:
        assert f.read() == param_docs.render(), 'run scripts/param_docs.py'
