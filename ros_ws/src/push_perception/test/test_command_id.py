"""CommandIds: unique across senders, recognises only its own ids."""
from push_perception.command_id import CommandIds


def test_ids_count_up_from_a_random_base():
    a, b = CommandIds(), CommandIds()
    assert a.base != b.base
    ids = [a.next() for _ in range(5)]
    assert ids == [a.base + k for k in range(1, 6)]
    assert not set(ids) & {b.next() for _ in range(5)}


def test_issued_knows_its_own_ids_only():
    a = CommandIds(base=1000)
    first = a.next()
    assert a.issued(first) and not a.issued(first + 1) and not a.issued(1000) and not a.issued(7)
    assert a.issued(a.next())


def test_bases_are_large_multiples_of_2_to_the_32():
    for _ in range(100):
        base = CommandIds().base
        assert base % (1 << 32) == 0 and (1 << 32) <= base < (1 << 63)
