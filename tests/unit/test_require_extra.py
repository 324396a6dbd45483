"""An optional part whose extra is absent says what needed it and how to install it."""

from __future__ import annotations

import pytest

from roadtrain.errors import MissingExtraError, RoadtrainError, require_extra


def test_missing_module_names_the_purpose_and_the_install_command() -> None:
    with pytest.raises(MissingExtraError) as info:
        require_extra("roadtrain_no_such_module", "plots", "plotting a road")
    message = str(info.value)
    assert "plotting a road needs roadtrain_no_such_module" in message
    assert "pip install 'roadtrain[plots]'" in message
    assert isinstance(info.value, ImportError) and isinstance(info.value, RoadtrainError)


def test_present_module_is_returned() -> None:
    import math

    assert require_extra("math", "plots", "anything") is math
