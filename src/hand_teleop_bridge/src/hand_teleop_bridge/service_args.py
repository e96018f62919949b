"""call_service `args` -> request dict, as rosbridge interprets them (no ROS import).

An object is used by field name; a list is zipped positionally onto the request's fields;
anything else (or null) means no args, and missing fields keep their defaults.
"""


def args_to_dict(req_cls, args):
    if isinstance(args, dict):
        return args
    if isinstance(args, list):
        if len(args) > len(req_cls.__slots__):
            from hand_teleop_bridge.errors import ConversionError

            raise ConversionError(
                f'{len(args)} positional args for {req_cls._type}, which has {len(req_cls.__slots__)} fields'
            )
        return dict(zip(req_cls.__slots__, args))
    return {}


def split_legacy_id(service):
    """'/rosbridge/topics#33' -> ('/rosbridge/topics', '33'); no '#' -> (service, None)."""
    name, sep, rid = service.partition('#')
    return (name, rid) if sep else (service, None)
