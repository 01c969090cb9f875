"""The contract file: its values as the constants, refused when a key is missing or unknown,
and installed where an install without the sources finds it."""
import pytest
import yaml

from push_perception import contract


def test_the_constants_are_the_file_s_values():
    values = yaml.safe_load(contract.contract_file().read_text())['contract']
    assert (contract.PLANE_HEIGHT, contract.PUSHER_RADIUS, contract.PUSH_WORKSPACE,
            contract.OBJECT_WORKSPACE, contract.POSITION_TOLERANCE, contract.ORIENTATION_TOLERANCE_DEG,
            contract.TABLE_FRAME) == (values['plane_height'], values['pusher_radius'],
                                      values['push_workspace'], values['object_workspace'],
                                      values['position_tolerance'], values['orientation_tolerance_deg'],
                                      values['table_frame'])


def test_a_file_with_a_missing_or_unknown_key_is_refused(tmp_path, monkeypatch):
    values = yaml.safe_load(contract.contract_file().read_text())['contract']
    broken = tmp_path / 'contract.yaml'
    monkeypatch.setattr(contract, 'contract_file', lambda: broken)
    for changed in ({k: v for k, v in values.items() if k != 'plane_height'},
                    {**values, 'plane_heigth': 0.03}):
        broken.write_text(yaml.safe_dump({'contract': changed}))
        with pytest.raises(ValueError, match='expected the keys'):
            contract._load()


def test_the_installed_copy_is_the_source_s():
    ament = pytest.importorskip('ament_index_python.packages')
    try:
        share = ament.get_package_share_directory('push_perception')
    except ament.PackageNotFoundError:
        pytest.skip('push_perception is not installed (make setup)')
    installed = (contract.contract_file().parent / 'contract.yaml').read_text()
    import pathlib
    assert (pathlib.Path(share) / 'config' / 'contract.yaml').read_text() == installed
