"""Declaring ROS parameters typed by their default, without letting `-p x:=0` kill a node.

rclpy fixes a parameter's type from its default and raises when an override has another type, so
`-p push_speed:=0` (an integer for a double) ended a node with a traceback. `declare` accepts an
integer for a double, and refuses any other type with a logged reason, keeping the default; a
later `set_parameters` of the wrong type is refused with the same reason.
"""
import weakref

from rcl_interfaces.msg import ParameterDescriptor, SetParametersResult
from rclpy.parameter import Parameter

_DEFAULTS: 'weakref.WeakKeyDictionary' = weakref.WeakKeyDictionary()   # node -> {name: default}
_TYPE_NAMES = {bool: 'bool', int: 'integer', float: 'double', str: 'string'}


def coerce(value, default):
    """(value as the type of `default`, '') or (None, reason) when it cannot be taken as one."""
    kind = type(default)
    if type(value) is kind:
        return value, ''
    if kind is float and type(value) is int:
        return float(value), ''
    expected = _TYPE_NAMES.get(kind, kind.__name__)
    return None, (f"takes {'an' if expected[0] in 'aeiou' else 'a'} {expected}, got "
                  f'{_TYPE_NAMES.get(type(value), type(value).__name__)} {value!r}')


def declare(node, name: str, default, description: str, read_only: bool = False):
    """Declare `name` with `default` and its description; returns the value to use. A read-only
    parameter cannot be set at run time (`ros2 param set` says so)."""
    descriptor = ParameterDescriptor(description=description, dynamic_typing=True, read_only=read_only)
    given = node.declare_parameter(name, default, descriptor).value
    value, problem = coerce(given, default)
    if problem:
        node.get_logger().error(f"parameter '{name}' {problem}: using the default {default!r}")
        value = default
    if not read_only and (type(given) is not type(value) or given != value):
        node.set_parameters([Parameter(name, value=value)])
    _typed_defaults(node)[name] = default
    return value


def _typed_defaults(node) -> dict:
    """The node's {name: default} of typed parameters, with the set-parameters guard installed once."""
    defaults = _DEFAULTS.get(node)
    if defaults is None:
        defaults = _DEFAULTS[node] = {}

        def guard(params):
            for p in params:
                if p.name in defaults:
                    _, problem = coerce(p.value, defaults[p.name])
                    if problem:
                        return SetParametersResult(successful=False,
                                                   reason=f"parameter '{p.name}' {problem}")
            return SetParametersResult(successful=True)
        node.add_on_set_parameters_callback(guard)
    return defaults
