"""``colcon build`` of the package, and every executable found the way ``ros2 run`` finds it.

``ros2 run squeal_ros <exe>`` resolves ``<ament prefix of squeal_ros>/lib/squeal_ros/<exe>``;
this test builds the package with colcon (from PyPI) into a temporary install space,
looks the prefix up with ament_index_python and finds each executable there (their
Ctrl-C is in test_ctrl_c.py).
"""
import os
import subprocess

from processes import install_env

EXECUTABLES = ['wheel', 'spectrum', 'controller', 'demo', 'record', 'route', 'view']


def test_ament_index_finds_the_package_and_its_share(install_space, monkeypatch):
    from ament_index_python.packages import get_package_prefix, get_package_share_directory
    monkeypatch.setenv('AMENT_PREFIX_PATH', str(install_space / 'squeal_ros'))
    prefix = get_package_prefix('squeal_ros')
    assert prefix == str(install_space / 'squeal_ros')
    share = get_package_share_directory('squeal_ros')
    assert os.path.exists(os.path.join(share, 'package.xml'))
    assert os.path.exists(os.path.join(share, 'config', 'wheel.yaml'))
    assert os.path.exists(os.path.join(share, 'config', 'wheels', 'freight_920.yaml'))
    for exe in EXECUTABLES + ['squeal']:
        path = os.path.join(prefix, 'lib', 'squeal_ros', exe)
        assert os.access(path, os.X_OK), exe


def test_squeal_cli_runs_from_the_install_space(install_space):
    exe = install_space / 'squeal_ros' / 'lib' / 'squeal_ros' / 'squeal'
    res = subprocess.run([str(exe), 'stability', '--json', '--params-file',
                          str(install_space / 'squeal_ros/share/squeal_ros/config/fig7a.yaml')],
                         env=install_env(install_space), capture_output=True, text=True,
                         timeout=120, cwd=install_space)
    assert res.returncode == 0, res.stderr
    assert '"growth_rate_per_s"' in res.stdout


def _launch_calls(path):
    """(action name, keyword arguments as AST nodes) of every call in a launch file."""
    import ast
    tree = ast.parse(open(path, encoding='utf-8').read())
    out = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Call):
            name = getattr(node.func, 'id', getattr(node.func, 'attr', ''))
            out.append((name, {k.arg: k.value for k in node.keywords}, node))
    return out


def test_launch_file_is_installed_and_names_only_what_exists(install_space):
    """ros2 launch is not on PyPI: check the installed launch file against the install.

    Every node it starts is an installed executable of this package, every parameter
    it sets is declared by that node, every launch argument it reads is declared, and
    the default params file exists in share/ and loads.
    """
    import ast

    from squeal_ros.params import load_params_file
    share = install_space / 'squeal_ros' / 'share' / 'squeal_ros'
    path = share / 'launch' / 'squeal.launch.py'
    assert path.exists(), 'colcon did not install launch/squeal.launch.py'
    assert (share / 'config' / 'foxglove_layout.json').exists(), 'layout not installed'
    calls = _launch_calls(path)
    declared = {ast.literal_eval(c[2].args[0]) for c in calls
                if c[0] == 'DeclareLaunchArgument'}
    used = {ast.literal_eval(c[2].args[0]) for c in calls if c[0] == 'LaunchConfiguration'}
    assert used <= declared, used - declared
    nodes = [c for c in calls if c[0] in ('Node', 'LifecycleNode')]
    started = {ast.literal_eval(kw['executable']) for _, kw, _ in nodes}
    assert started == {'wheel', 'spectrum', 'controller', 'view'}
    lib = install_space / 'squeal_ros' / 'lib' / 'squeal_ros'
    from squeal_ros.live import spectrum_stream
    from squeal_ros.nodes import view, wheel
    from squeal_ros.params.controller import CONTROLLER_SPECS
    specs = {'wheel': wheel.node_specs(), 'spectrum': spectrum_stream.node_specs(),
             'controller': CONTROLLER_SPECS, 'view': view.node_specs()}
    for _name, kw, _ in nodes:
        exe = ast.literal_eval(kw['package']), ast.literal_eval(kw['executable'])
        assert exe[0] == 'squeal_ros' and os.access(lib / exe[1], os.X_OK), exe
        names = {s.name for s in specs[exe[1]]}
        for item in kw['parameters'].elts:
            if isinstance(item, ast.Dict):
                for key in item.keys:
                    assert ast.literal_eval(key) in names, (exe[1], ast.literal_eval(key))
    # the default params file: os.path.join(share, 'config', 'wheel.yaml')
    default = [c for c in calls if c[0] == 'DeclareLaunchArgument'
               and ast.literal_eval(c[2].args[0]) == 'params_file'][0][1]['default_value']
    parts = [ast.literal_eval(a) for a in default.args[1:]]
    params_file = share.joinpath(*parts)
    assert params_file.exists(), params_file
    assert load_params_file(str(params_file))['friction.law'] == 'stick_slip'
