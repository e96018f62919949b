"""Glob allow-lists for what a client may publish, subscribe, call, provide and read/write as params.

Patterns are fnmatch globs matched case-sensitively against resolved names ('*' also matches '/',
as in rosbridge's topics_glob). An empty list allows nothing.
"""

from dataclasses import dataclass
from fnmatch import fnmatchcase
from typing import Tuple


def matches(patterns, name):
    return any(fnmatchcase(name, p) for p in patterns)


@dataclass(frozen=True)
class AllowList:
    publish: Tuple[str, ...] = ()
    subscribe: Tuple[str, ...] = ()
    call: Tuple[str, ...] = ()
    provide: Tuple[str, ...] = ()
    param_read: Tuple[str, ...] = ()
    param_write: Tuple[str, ...] = ()

    def may_publish(self, topic):
        return matches(self.publish, topic)

    def may_subscribe(self, topic):
        return matches(self.subscribe, topic)

    def may_call(self, service):
        return matches(self.call, service)

    def may_provide(self, service):
        return matches(self.provide, service)

    def may_read_param(self, name):
        return matches(self.param_read, name)

    def may_write_param(self, name):
        return matches(self.param_write, name)

    def topic_visible(self, topic):
        return self.may_publish(topic) or self.may_subscribe(topic)


ALLOW_ALL = AllowList(('*',), ('*',), ('*',), ('*',), ('*',), ('*',))
