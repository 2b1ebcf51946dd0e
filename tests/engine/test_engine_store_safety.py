"""``--resume`` reads data only: no pickle, exact round-trip, bad files planned again."""

from __future__ import annotations

import hashlib
import json
import pickle
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from engine_reference import Reference

from orchard.output import folder as out_folder
from orchard.plan.codec import CodecError, dataclass_family, decode, encode
from orchard.plan.store import TreeStore, decode_tree, encode_tree, fingerprint, payload_text
from orchard.plan.tasks import tree_tasks


class _Payload:
    """Unpickling this writes a file: proof that code ran."""

    def __init__(self, sentinel: Path) -> None:
        self.sentinel = sentinel

    def __reduce__(self) -> Any:
        return (exec, (f"open({str(self.sentinel)!r}, 'w').write('ran')",))


def _malicious(sentinel: Path) -> bytes:
    return pickle.dumps(_Payload(sentinel))


def test_crafted_pickles_in_the_store_never_run(reference: Reference, tmp_path: Path) -> None:
    sentinel = tmp_path / "code-ran"
    folder = tmp_path / ".trees"
    folder.mkdir()
    tasks = tree_tasks(reference.world, reference.robot, reference.params)
    for task in tasks:
        for suffix in (".pkl", ".json"):
            (folder / f"{task.tree.id}{suffix}").write_bytes(_malicious(sentinel))
    store = TreeStore(folder)
    assert all(store.load(task) is None for task in tasks)
    assert store.loaded == 0
    assert not sentinel.exists()


def test_resume_over_a_crafted_pickle_plans_again(cli: Callable[..., Any], tmp_path: Path) -> None:
    from test_cli import small_csv

    sentinel = tmp_path / "code-ran"
    out = tmp_path / "out"
    (out / ".trees").mkdir(parents=True)
    out_folder.write_marker(out)
    (out / ".trees" / "t0.pkl").write_bytes(_malicious(sentinel))
    (out / ".trees" / "t0.json").write_bytes(_malicious(sentinel))
    argv = ["plan", "--apples", str(small_csv(tmp_path)), "--units", "cm", "--out", str(out)]
    run = cli(*argv, "--workers", "1", "--quiet", "--resume")
    assert run.code == 0, run.err
    assert not sentinel.exists()
    assert (out / "plan.json").is_file()
    assert "resumed" not in run.err


def test_stored_trees_are_json_and_round_trip_exactly(reference: Reference) -> None:
    tasks = tree_tasks(reference.world, reference.robot, reference.params)
    for task in tasks:
        data = (reference.store_dir / f"{task.tree.id}.json").read_bytes()
        record = json.loads(data)
        assert record["fingerprint"] == fingerprint(task)
        plan = decode_tree(data, fingerprint(task))
        assert plan is not None
        assert encode_tree(plan, fingerprint(task)) == data


def _rewrite(path: Path, change: Callable[[dict[str, Any]], None]) -> None:
    record = json.loads(path.read_bytes())
    change(record)
    path.write_text(json.dumps(record))


def _flip_a_float(record: dict[str, Any]) -> None:
    zone = record["payload"]["fields"]["zones"]["items"][0]
    zone["fields"]["arm_m"] += 1.0


def _unknown_class(record: dict[str, Any]) -> None:
    record["payload"]["class"] = "Popen"


def _object_array(record: dict[str, Any]) -> None:
    zone = record["payload"]["fields"]["zones"]["items"][0]
    zone["fields"]["center"]["dtype"] = "|O"


@pytest.mark.parametrize(
    "change",
    [_flip_a_float, _unknown_class, _object_array],
    ids=["payload changed (hash mismatch)", "unknown class", "object array"],
)
def test_tampered_files_are_planned_again(
    reference: Reference, tmp_path: Path, change: Callable[[dict[str, Any]], None]
) -> None:
    task = tree_tasks(reference.world, reference.robot, reference.params)[0]
    folder = tmp_path / ".trees"
    folder.mkdir()
    path = folder / f"{task.tree.id}.json"
    path.write_bytes((reference.store_dir / path.name).read_bytes())
    assert TreeStore(folder).load(task) is not None
    _rewrite(path, change)
    if change is not _flip_a_float:  # keep the hash right, so the decoder itself refuses
        record = json.loads(path.read_bytes())
        record["sha256"] = hashlib.sha256(payload_text(record["payload"])).hexdigest()
        path.write_text(json.dumps(record))
    assert TreeStore(folder).load(task) is None


# A result family with every kind of field, as another developer might add them.


@dataclass(frozen=True)
class _Inner:
    count: int = 0
    ratio: float = 0.5


@dataclass(frozen=True, eq=False)
class _Leaf:
    where: np.ndarray
    order: tuple[int, ...]
    inner: _Inner
    note: str | None = None


@dataclass(frozen=True, eq=False)
class _Root:
    leaves: tuple[_Leaf, ...]
    pairs: tuple[tuple[int, str], ...]
    flags: np.ndarray
    ids: np.ndarray
    scalar: np.float32
    counts: dict[str, int] = field(default_factory=dict)
    values: list[float] = field(default_factory=list)
    ok: bool = True


def test_codec_walks_any_new_fields_exactly() -> None:
    root = _Root(
        leaves=(
            _Leaf(np.array([[0.1, -0.0, 1e-300]]), (3, 1), _Inner(2, float("nan")), "x"),
            _Leaf(np.zeros((0, 3)), (), _Inner()),
        ),
        pairs=((1, "too far"),),
        flags=np.array([True, False]),
        ids=np.arange(5, dtype=np.int32)[::2],
        scalar=np.float32(1.25),
        counts={"moves": 4},
        values=[1 / 3, float("inf")],
        ok=False,
    )
    family = dataclass_family(_Root)
    assert set(family) == {"_Root", "_Leaf", "_Inner"}
    data = json.loads(json.dumps(encode(root, family)))
    back = decode(data, family)
    assert isinstance(back, _Root) and isinstance(back.leaves[0].inner, _Inner)
    assert json.dumps(encode(back, family)) == json.dumps(encode(root, family))
    a = back.leaves[0].where
    assert a.dtype == np.float64 and a.shape == (1, 3) and np.signbit(a[0, 1])
    assert back.ids.dtype == np.int32 and back.ids.tolist() == [0, 2, 4]
    assert type(back.scalar) is np.float32 and back.pairs == ((1, "too far"),)
    assert back.counts == {"moves": 4} and back.values == [1 / 3, float("inf")]
    assert back.leaves[1].order == () and back.leaves[1].note is None


def test_codec_refuses_what_it_cannot_store() -> None:
    family = dataclass_family(_Root)
    with pytest.raises(CodecError):
        encode({1, 2}, family)
    with pytest.raises(CodecError):
        encode(np.array([object()]), family)
    with pytest.raises(CodecError):
        decode({"$": "dataclass", "class": "_Root", "fields": {}}, family)
