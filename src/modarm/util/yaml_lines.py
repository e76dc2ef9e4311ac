"""Line numbers of an assembly file's chain entries, for the errors that name an instance.

Errors raised while an assembly is checked and built name the instance (``'l1'``)
or the entry (``chain[3]``); :func:`add_line` finds that entry's line in the YAML
text and puts it into the message (``paper_a.yaml: line 7: instance 'l1' ...``) and
into ``err.line``.
"""

from __future__ import annotations

import re

import yaml

from modarm.errors import ModarmError

_INSTANCE = re.compile(r"instance '([^']+)'")
_ENTRY = re.compile(r"chain\[(\d+)\]")


def chain_lines(text: str) -> dict[str, int]:
    """1-based line of every chain entry, by instance name and by ``chain[i]``."""
    try:
        root = yaml.compose(text, Loader=yaml.SafeLoader)
    except yaml.YAMLError:
        return {}
    if not isinstance(root, yaml.MappingNode):
        return {}
    out: dict[str, int] = {}
    for key, value in root.value:
        if key.value != "chain" or not isinstance(value, yaml.SequenceNode):
            continue
        for i, item in enumerate(value.value):
            line = item.start_mark.line + 1
            out[f"chain[{i}]"] = line
            if isinstance(item, yaml.MappingNode):
                for k, v in item.value:
                    if k.value == "name" and isinstance(v, yaml.ScalarNode):
                        out.setdefault(v.value, line)
    return out


def add_line(err: ModarmError, text: str) -> ModarmError:
    """Put the line of the chain entry ``err`` is about into its message (in place)."""
    if getattr(err, "line", None) is not None:
        return err
    message = str(err)
    child = getattr(err, "child", None)
    keys = [getattr(err, "instance", None), child.split(".")[0] if child else None]
    keys += [f"chain[{m}]" for m in _ENTRY.findall(message)] + _INSTANCE.findall(message)
    lines = chain_lines(text)
    line = next((lines[k] for k in keys if k and k in lines), None)
    if line is None:
        return err
    err.line = line
    prefix = f"{err.source}: " if err.source else ""
    rest = message[len(prefix) :] if prefix and message.startswith(prefix) else message
    err.args = (f"{prefix}line {line}: {rest}",)
    return err
