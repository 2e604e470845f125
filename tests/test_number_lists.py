"""The one grammar of --members, --points, --rows and --predict (erosim.number_lists)."""
import pytest
from hypothesis import given
from hypothesis import strategies as st

from erosim.number_lists import describe_numbers, parse_number_list


def test_numbers_and_ranges_keep_the_order_given_and_drop_repeats():
    assert parse_number_list("8,6,7", "--points", range(1, 9), "points") == [8, 6, 7]
    assert parse_number_list("3, 1-2 ,3,2", "--points", [1, 2, 3], "points") == [3, 1, 2]
    assert parse_number_list("0 - 2", "--members", range(5), "members") == [0, 1, 2]


def test_each_refusal_names_the_option_the_part_and_what_is_allowed():
    with pytest.raises(ValueError, match=r"--points '2,9': 9 not among the points \(1-2, 5\)"):
        parse_number_list("2,9", "--points", [1, 2, 5], "points")
    # a gap inside the known numbers is named number by number
    with pytest.raises(ValueError, match=r"--points '1-5': 3, 4 not among the points \(1-2, 5\)"):
        parse_number_list("1-5", "--points", [1, 2, 5], "points")
    with pytest.raises(ValueError, match=r"'6-4' runs backwards \(write 4-6\)"):
        parse_number_list("6-4", "--rows", range(10), "points")
    for bad in ("", "1,,2", "-3", "1-", "a", "1.5", "1-2-3"):
        with pytest.raises(ValueError, match="is not a number or a range a-b"):
            parse_number_list(bad, "--members", range(10), "members")
    with pytest.raises(ValueError, match=r"not among the members \(none\)"):
        parse_number_list("0", "--members", [], "members")


def test_a_range_far_past_the_known_numbers_is_refused_without_expanding_it():
    with pytest.raises(ValueError, match=r"124-1000000000000 not among the members \(0-123\)"):
        parse_number_list("100-1000000000000", "--members", range(124), "members")


def test_runs_are_folded_when_numbers_are_described():
    assert describe_numbers([7, 0, 1, 2, 5, 8, 2]) == "0-2, 5, 7-8"
    assert describe_numbers([]) == ""


@given(st.sets(st.integers(0, 60), min_size=1))
def test_the_description_of_a_set_parses_back_to_it(numbers):
    text = describe_numbers(numbers)
    assert set(parse_number_list(text, "--members", range(61), "members")) == numbers
