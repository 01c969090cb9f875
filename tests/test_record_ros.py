import json, pathlib, sys, time, subprocess
sys.path.insert(0, str(pathlib.Path(__file__).parents[1] / 'scratch'))

from support.processes import Processes, output_of, stop
from bag import summary
from topic_script import TOPICS

HERE = pathlib.Path(__file__).parents[1] / 'scratch'


def test_record_every_topic_with_exact_counts(tmp_path):
    with Processes(140) as procs:
        rec = procs.start([sys.executable, str(HERE / 'recorder.py'), '-o', str(tmp_path / 'bag')])
        script = procs.run([sys.executable, str(HERE / 'topic_script.py'), '--seconds', '4'], timeout=60)
        assert script.returncode == 0, script.stderr
        sent = json.loads(script.stdout.strip().splitlines()[-1])
        assert stop(rec) == 0, output_of(rec)
    got = summary(tmp_path / 'bag')
    expected = {t: (f'{cls.__module__.split(".")[0]}/msg/{cls.__name__}', n)
                for t, n in sent.items() for cls in [TOPICS[t][0]]}
    assert got == expected
    assert sent['/joint_states'] >= 120
