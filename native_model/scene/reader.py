"""Reading a scene file: UTF-8 YAML, duplicate keys refused, YAML 1.2 floats, a size limit."""
import re
from pathlib import Path

import yaml

from ..errors import SceneError


class _UniqueKeyLoader(yaml.SafeLoader):
    """SafeLoader that refuses duplicate keys (PyYAML keeps the last silently) and reads
    floats as YAML 1.2 does: ``1e-5``, ``1E-5`` and ``2e3`` are numbers (YAML 1.1, PyYAML's
    default, reads an exponent without a dot or without a sign as a string).  Merge keys
    (``<<: *defaults``) work as in YAML 1.1; a key given beside a merge overrides it."""


# YAML 1.2 core-schema floats that the YAML 1.1 resolver misses: an exponent with no dot
# or no sign.  The 1.1 resolvers stay first, so 5 is still an int and 1.0e-5 a float.
_FLOAT_12 = re.compile(r"^[-+]?(?:[0-9][0-9_]*(?:\.[0-9_]*)?|\.[0-9_]+)[eE][-+]?[0-9]+$")
_UniqueKeyLoader.add_implicit_resolver("tag:yaml.org,2002:float", _FLOAT_12, list("-+.0123456789"))


def _construct_mapping(loader, node, deep=False):
    seen = set()
    for key_node, _ in node.value:
        if key_node.tag == "tag:yaml.org,2002:merge":
            continue
        key = loader.construct_object(key_node, deep=deep)
        if isinstance(key, (list, dict, set)):
            raise yaml.constructor.ConstructorError(
                None, None, f"a key must be a name or a number, got {type(key).__name__} {key!r}",
                key_node.start_mark)
        if key in seen:
            raise yaml.constructor.ConstructorError(
                None, None, f"duplicate key {key!r}", key_node.start_mark)
        seen.add(key)
    return loader.construct_mapping(node, deep)


_UniqueKeyLoader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG, _construct_mapping)


def parse_yaml(text, source="<text>"):
    """The scene reader's YAML (duplicate keys refused, YAML 1.2 floats); errors as SceneError."""
    try:
        return yaml.load(text, Loader=_UniqueKeyLoader)
    except RecursionError:
        raise SceneError(source, "(yaml)", "nested too deeply", "flatten the file") from None
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None) or getattr(exc, "context_mark", None)
        where = f"line {mark.line + 1}" if mark is not None else "(yaml)"
        problem = getattr(exc, "problem", None) or str(exc).splitlines()[0]
        raise SceneError(source, where, f"not valid YAML: {problem}", "fix the syntax") from None


MAX_SCENE_BYTES = 64 * 2 ** 20


def read_yaml(path):
    path = Path(path)
    if not path.is_file():
        raise SceneError(path, "(file)", "no such scene file" if not path.exists() else "not a file",
                         "check the path")
    try:
        if path.stat().st_size > MAX_SCENE_BYTES:
            raise SceneError(path, "(file)", f"{path.stat().st_size} bytes is not a scene file",
                             "give a YAML scene (generators such as block: keep files small)")
        raw = path.read_bytes()
    except OSError as exc:
        raise SceneError(path, "(file)", f"cannot be read: {exc.strerror or exc}",
                         "check its permissions") from None
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise SceneError(path, "(file)", f"is not UTF-8 text (byte {exc.start})",
                         "save it as UTF-8") from None
    return parse_yaml(text, path)
