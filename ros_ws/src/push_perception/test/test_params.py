"""params.declare: an int given for a double is taken; other types are refused with a reason."""
import pytest
import rclpy
from rclpy.node import Node
from rclpy.parameter import Parameter

from push_perception.params import coerce, declare


def test_coerce_takes_ints_for_doubles_and_refuses_other_types():
    assert coerce(0, 0.05) == (0.0, '') and type(coerce(0, 0.05)[0]) is float
    assert coerce(3, 2) == (3, '') and coerce('x', 'y') == ('x', '')
    assert coerce('fast', 0.05) == (None, "takes a double, got string 'fast'")
    assert coerce(1, False)[1] == 'takes a bool, got integer 1'
    assert coerce(True, 2)[1] == 'takes an integer, got bool True'
    assert coerce(2.5, 2)[1] == 'takes an integer, got double 2.5'


@pytest.fixture
def node():
    context = rclpy.Context()
    rclpy.init(context=context, domain_id=160,
               args=['--ros-args', '-p', 'speed:=0', '-p', 'rate:=fast', '-p', 'count:=3'])
    n = Node('params_test', context=context)
    yield n
    n.destroy_node()
    context.try_shutdown()


def test_overrides_of_the_wrong_type_keep_the_default_and_ints_become_doubles(node):
    assert declare(node, 'speed', 0.05, 'm/s') == 0.0
    assert type(node.get_parameter('speed').value) is float
    assert declare(node, 'rate', 2.0, 'Hz') == 2.0          # refused: a string for a double
    assert node.get_parameter('rate').value == 2.0
    assert declare(node, 'count', 1, 'n') == 3
    assert declare(node, 'name', 'arrow', 'object') == 'arrow'
    assert node.describe_parameter('speed').description == 'm/s'


def test_later_sets_of_the_wrong_type_are_refused_with_a_reason(node):
    declare(node, 'speed', 0.05, 'm/s')
    refused, = node.set_parameters([Parameter('speed', value='slow')])
    assert not refused.successful and refused.reason == "parameter 'speed' takes a double, got string 'slow'"
    assert node.get_parameter('speed').value == 0.0
    taken, = node.set_parameters([Parameter('speed', value=1)])
    assert taken.successful
