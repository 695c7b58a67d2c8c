"""The command line's options: the flags of usecases.flags added to a typer command, handed to it as `given`."""

from __future__ import annotations

import functools
import inspect
from collections.abc import Callable
from typing import Annotated, Any, Optional

import typer

from ..usecases.flags import Flag


def with_options(*groups: tuple[Flag, ...]) -> Callable[[Callable[..., Any]], Callable[..., Any]]:
    """Add the groups' options to a command, which receives the values given as `given` = {(section, key): value}."""
    options = [opt for group in groups for opt in group]

    def decorate(command: Callable[..., Any]) -> Callable[..., Any]:
        signature = inspect.signature(command, eval_str=True)
        own = [p for p in signature.parameters.values() if p.name != "given"]
        added = [inspect.Parameter(opt.param, inspect.Parameter.KEYWORD_ONLY, default=None,
                                   annotation=Annotated[Optional[opt.kind], typer.Option(opt.flag, help=opt.help,
                                                                                       metavar=opt.metavar)])
                 for opt in options]

        @functools.wraps(command)
        def wrapper(**kwargs: Any) -> Any:
            given: dict[tuple[str, str], Any] = {}
            for opt in options:
                value = kwargs.pop(opt.param)
                if value is not None:
                    given[(opt.section, opt.key)] = opt.parse(value, opt.flag) if opt.parse else value
            return command(**kwargs, given=given)

        wrapper.__signature__ = signature.replace(parameters=own + added)  # type: ignore[attr-defined]
        wrapper.__annotations__ = {}
        return wrapper

    return decorate
