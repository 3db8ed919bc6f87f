import json
import math

from goalie.output import write_json


def test_write_json_turns_non_finite_numbers_into_null(tmp_path):
    p = tmp_path / "sub" / "r.json"
    write_json(p, {"a": math.nan, "b": [1.5, math.inf, -math.inf], "c": {"d": (2, math.nan)}})
    # Strict JSON: a reader that rejects NaN accepts it.
    d = json.loads(p.read_text(), parse_constant=lambda c: (_ for _ in ()).throw(ValueError(c)))
    assert d == {"a": None, "b": [1.5, None, None], "c": {"d": [2, None]}}
