"""The READMEs' parameter tables and the comments of the config/ YAML files, written from
the nodes' ParameterSpec tables, so that each parameter's meaning is written once.

    scripts/parameter_docs           # rewrite the tables and the comments
    scripts/parameter_docs --check   # exit 1 naming each file that has drifted (a test runs it)

A README's table stands between `<!-- parameters: <node> -->` and `<!-- end parameters -->`;
a YAML file keeps its values and the lines above its first node; each parameter's comment is
its description, wrapped.
"""

import argparse
import re
import sys
import textwrap
from dataclasses import dataclass
from pathlib import Path
from typing import Dict, List, Sequence, Tuple

from dec_bags.workspace import WORKSPACE
from dec_common.core.parameter_spec import ParameterSpec
from face_detection.face_detection_parameters import PARAMETERS as FACE
from hri_bridge.hri_bridge_parameters import PARAMETERS as HRI_BRIDGE
from person_detection.person_detection_parameters import PARAMETERS as PERSON
from speech_event.speech_event_parameters import (AUDIO_RECORDER_PARAMETERS,
                                                  SPEAKER_MATCHING_PARAMETERS,
                                                  SPEECH_LOCALIZATION_PARAMETERS,
                                                  SPEECH_RECOGNITION_PARAMETERS)

COMMENT_WIDTH = 95
TABLE_END = '<!-- end parameters -->'
HEADER = ('| name | type | default | range / choices | live / read-only | meaning |\n'
          '|---|---|---|---|---|---|')


@dataclass(frozen=True)
class NodeParameters:
    node: str
    specs: Tuple[ParameterSpec, ...]
    readme: str       # relative to the workspace
    config: str


NODES = (
    NodeParameters('person_detection', PERSON, 'person_detection/README.md',
                   'person_detection/config/person_detection_configuration.yaml'),
    NodeParameters('face_detection', FACE, 'face_detection/README.md',
                   'face_detection/config/face_detection_configuration.yaml'),
    NodeParameters('speech_recognition', SPEECH_RECOGNITION_PARAMETERS,
                   'speech_event/README.md',
                   'speech_event/config/speech_event_configuration.yaml'),
    NodeParameters('speech_localization', SPEECH_LOCALIZATION_PARAMETERS,
                   'speech_event/README.md',
                   'speech_event/config/speech_event_configuration.yaml'),
    NodeParameters('audio_recorder', AUDIO_RECORDER_PARAMETERS, 'speech_event/README.md',
                   'speech_event/config/speech_event_configuration.yaml'),
    NodeParameters('speaker_matching', SPEAKER_MATCHING_PARAMETERS, 'speech_event/README.md',
                   'speech_event/config/speech_event_configuration.yaml'),
    NodeParameters('ros4hri_bridge', HRI_BRIDGE, 'hri_bridge/README.md',
                   'hri_bridge/config/hri_bridge_configuration.yaml'),
)


def type_name(spec: ParameterSpec) -> str:
    def scalar(value) -> str:
        return {bool: 'bool', int: 'int', float: 'double', str: 'string'}[type(value)]
    if isinstance(spec.default, (list, tuple)):
        return scalar(spec.default[0] if spec.default else '') + '[]'
    return scalar(spec.default)


def value_text(value) -> str:
    """A value as it is written in YAML."""
    if isinstance(value, bool):
        return 'true' if value else 'false'
    if isinstance(value, (list, tuple)):
        return '[' + ', '.join(value_text(item) for item in value) + ']'
    if isinstance(value, str):
        return value if value else '""'
    return repr(value)


def range_text(spec: ParameterSpec) -> str:
    if spec.choices:
        return ', '.join(f'`{value_text(choice)}`' for choice in spec.choices)
    if spec.minimum is None and spec.maximum is None:
        return ''
    low = '' if spec.minimum is None else value_text(spec.minimum)
    high = '' if spec.maximum is None else value_text(spec.maximum)
    return f'{low} – {high}'.strip()


def table(specs: Sequence[ParameterSpec]) -> str:
    # a '|' in a description ("|yaw|") would end its cell
    rows = [f'| `{spec.name}` | {type_name(spec)} | `{value_text(spec.default)}` | '
            f'{range_text(spec)} | {"live" if spec.live else "read-only"} | '
            f'{spec.description.replace("|", chr(92) + "|")} |' for spec in specs]
    return '\n'.join([HEADER, *rows])


def with_tables(readme: str, tables: Dict[str, str], where: str) -> str:
    """`readme` with the table of each node between its markers; ValueError when a marker is
    missing."""
    for node, text in tables.items():
        pattern = re.compile(rf'(<!-- parameters: {re.escape(node)} -->\n).*?(\n{TABLE_END})',
                             re.DOTALL)
        if not pattern.search(readme):
            raise ValueError(f'{where}: no "<!-- parameters: {node} -->" ... '
                             f'"{TABLE_END}" markers')
        readme = pattern.sub(lambda match: match.group(1) + text + match.group(2), readme)
    return readme


def comment(spec: ParameterSpec, indent: str) -> List[str]:
    """The description, with its range or choices and whether it is live: what the README's
    table row says."""
    limits = range_text(spec).replace('`', '').replace(' – ', ' to ')
    text = spec.description + (f' One of: {limits}.' if spec.choices else
                               f' Range {limits}.' if limits else '') + \
        (' Can be set at run time.' if spec.live else '')
    return textwrap.wrap(text, COMMENT_WIDTH, initial_indent=indent + '# ',
                         subsequent_indent=indent + '# ', break_on_hyphens=False)


def with_comments(config: str, specs: Dict[str, Sequence[ParameterSpec]], where: str) -> str:
    """The YAML text with each parameter's comment written from its description; the values
    and the lines before the first node are kept. ValueError names a key without a spec."""
    lines = config.splitlines()
    out: List[str] = []
    node = None
    for line in lines:
        node_key = re.match(r'^(\w+):\s*$', line)
        parameter = re.match(r'^(\s+)(\w+):\s*\S', line)
        if node_key:
            node = node_key.group(1)
        if node is not None and line.startswith(' ') and line.strip().startswith('#'):
            continue          # a parameter's comment, written anew below
        if parameter and node in specs:
            indent, name = parameter.groups()
            by_name = {spec.name: spec for spec in specs[node]}
            if name not in by_name:
                raise ValueError(f'{where}: {node}.{name} is not one of its parameters')
            out += comment(by_name[name], indent)
        out.append(line)
    return '\n'.join(out) + '\n'


def written() -> Dict[Path, Tuple[str, str]]:
    """Every README and YAML file: (as it reads, as it should read)."""
    texts: Dict[Path, Tuple[str, str]] = {}
    for kind in ('readme', 'config'):
        paths = dict.fromkeys(getattr(entry, kind) for entry in NODES)
        for relative in paths:
            path = WORKSPACE / relative
            entries = [entry for entry in NODES if getattr(entry, kind) == relative]
            current = path.read_text(encoding='utf-8')
            texts[path] = current, with_tables(
                current, {e.node: table(e.specs) for e in entries}, relative) \
                if kind == 'readme' else \
                with_comments(current, {e.node: e.specs for e in entries}, relative)
    return texts


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--check', action='store_true',
                        help='change nothing; exit 1 naming the files that differ')
    args = parser.parse_args(argv)
    drifted = {path: wanted for path, (current, wanted) in written().items()
               if current != wanted}
    if args.check:
        for path in drifted:
            print(f'{path.relative_to(WORKSPACE)}: differs from the parameter tables; run '
                  'scripts/parameter_docs', file=sys.stderr)
        return 1 if drifted else 0
    for path, text in drifted.items():
        path.write_text(text, encoding='utf-8')
    print(f'{len(drifted)} file(s) rewritten')
    return 0


if __name__ == '__main__':
    sys.exit(main())
