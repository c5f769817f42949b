"""A wheel's start-up in this process: the start line of an overdamped model, and the
``squeal params --yaml`` template as the file a node starts from."""
from rclpy.parameter import Parameter

from squeal_ros.cli import main as cli_main
from squeal_ros.nodes.wheel import WheelNode
from squeal_ros.params import SPEC_BY_NAME, defaults, resolve

from helpers import write


def test_start_line_of_an_overdamped_model_does_not_stop_the_wheel(ros_context):
    """The creep curve at V = 0 overdamps modes: the start line says so, the wheel starts."""
    from squeal_ros.model import build_model
    from squeal_ros.model.margins import describe
    from squeal_ros.nodes.wheel import WheelNode
    text = describe(build_model({'friction.law': 'creep_curve', 'crabbing_speed': 0.0}))
    assert text.startswith('law creep_curve, dF/dv ') and 'stability not known' in text
    node = WheelNode(autostart=False, context=ros_context, parameter_overrides=[
        Parameter('friction.law', value='creep_curve'), Parameter('crabbing_speed', value=0.0)])
    try:
        assert node.crabbing_speed == 0.0
    finally:
        node.destroy_node()




def test_a_scalar_loss_factor_reaches_the_wheel_as_a_one_element_list(ros_context):
    """``--ros-args -p modes.loss_factor:=0.01`` (rcl reads a double) is the declared
    double array [0.01], one eta for every mode, as in the CLI."""
    node = WheelNode(autostart=False, context=ros_context,
                     cli_args=['--ros-args', '-p', 'modes.loss_factor:=0.01'])
    try:
        p = node.get_parameter('modes.loss_factor')
        assert p.type_ == Parameter.Type.DOUBLE_ARRAY and list(p.value) == [0.01]
        eta = node.model.modes.loss_factor
        assert len(eta) == len(SPEC_BY_NAME['modes.m'].default) and all(eta == 0.01)
    finally:
        node.destroy_node()


def test_params_yaml_is_a_complete_loadable_template(capsys, tmp_path, ros_context):
    assert cli_main(['params', '--yaml']) == 0
    text = capsys.readouterr().out
    path = write(tmp_path, 'all.yaml', text)
    assert resolve([path], group=None) == defaults(None)      # every parameter, at default
    comments, stack, pending = {}, [], []
    for ln in text.splitlines()[6:]:          # below '/**:' and 'ros__parameters:'
        body = ln.strip()
        if body.startswith('# ====='):            # a group heading
            continue
        if body.startswith('#'):
            pending.append(body.lstrip('# '))
            continue
        if not body:
            continue
        depth = (len(ln) - len(ln.lstrip()) - 4) // 2
        key, _, value = body.partition(':')
        stack[depth:] = [key]
        if value.strip():
            comments['.'.join(stack)] = ' '.join(pending)
        pending = [] if value.strip() else pending
    assert set(comments) == set(SPEC_BY_NAME)
    for spec in SPEC_BY_NAME.values():
        comment = comments[spec.name]
        assert comment.startswith(spec.description.split('.')[0]), spec.name
        assert f'allowed: {spec.range_text()}.' in comment, spec.name
        if spec.unit:
            assert f'Unit: {spec.unit};' in comment, spec.name
    # ROS reads it too: a wheel started on it has the defaults
    wheel = WheelNode(context=ros_context, autostart=False,
                      cli_args=['--ros-args', '--params-file', path])
    try:
        assert wheel.get_parameter('friction.gamma').value == 15000.0
        assert list(wheel.get_parameter('modes.m').value) == [0, 1, 2, 3, 4]
        assert list(wheel.get_parameter('modes.frequency_hz').value) == []
        assert wheel.get_parameter('friction.law').value == 'stick_slip'
    finally:
        wheel.destroy_node()
