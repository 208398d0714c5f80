"""The node-test fixtures (``client``, ``sim``, ``start_model`` of
``tests/nodes/graph_client.py``) as a plugin for the reliability tests: modules name it in
``pytest_plugins``."""

import sys
from pathlib import Path

NODE_TESTS = Path(__file__).resolve().parents[1] / "nodes"
if str(NODE_TESTS) not in sys.path:
    sys.path.insert(0, str(NODE_TESTS))

from graph_client import GraphClient, client, sim, start_model  # noqa: E402, F401
