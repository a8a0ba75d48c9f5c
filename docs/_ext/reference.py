"""Placeholder until the reference generator lands: registers the extension."""


def setup(app):
    return {"parallel_read_safe": True}
