"""Every notation round-trips on the valid diagrams of tests/strategies.py (curves and grown by moves)."""

from hypothesis import given
from strategies import diagrams

from knotcore.diagram import Diagram, End
from knotcore.notation import (
    from_json,
    parse,
    parse_gauss,
    parse_knotinfo,
    parse_pd,
    parse_seed,
    to_gauss,
    to_json,
    to_knotinfo,
    to_pd,
    to_seed,
)


def unsigned(d: Diagram) -> Diagram:
    return Diagram(d.strands)


@given(diagrams())
def test_gauss_and_json_round_trip(d):
    assert parse_gauss(to_gauss(d)) == d
    assert from_json(to_json(d)) == d
    assert parse(to_gauss(d)) == d


@given(diagrams())
def test_knotinfo_round_trips_when_it_can_say_everything(d):
    closed = {st.closed for st in d.strands}
    ends = {e for st in d.strands if not st.closed for e in (st.head, st.tail)}
    if len(closed) == 1 and ends <= {End.FREE}:
        assert parse_knotinfo(to_knotinfo(d), closed=closed.pop()) == unsigned(d)


@given(diagrams())
def test_seed_round_trips_on_open_ropes(d):
    if all(not st.closed for st in d.strands):
        back = parse_seed(to_seed(d))
        assert back == unsigned(d)


@given(diagrams())
def test_pd_round_trips_up_to_labels(d):
    ends = {e for st in d.strands if not st.closed for e in (st.head, st.tail)}
    if ends <= {End.FREE} and all(len(st) for st in d.strands):
        back = parse_pd(to_pd(d))
        assert (
            back.canonical() == d.canonical()
            or back.canonical()
            == d.reverse(
                [s for s, st in enumerate(d.strands) if st.closed and all(p.over for p in st.passages)]
            ).canonical()
        )
