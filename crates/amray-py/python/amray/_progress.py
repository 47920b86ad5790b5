"""The progress bar behind ``Scene.render(progress=True)``: a tqdm bar (``tqdm.auto``, so
a notebook gets its widget), driven by the renderer's ``(done, total)`` reports."""


def bar(desc="rendering"):
    """A callable ``f(done, total)`` that shows and closes a tqdm bar."""
    try:
        from tqdm.auto import tqdm
    except ImportError as e:
        raise ImportError("progress=True needs tqdm (pip install tqdm); "
                          "or pass a callable f(done, total)") from e
    state = {"bar": None}

    def update(done, total):
        if state["bar"] is None:
            state["bar"] = tqdm(total=total, desc=desc)
        b = state["bar"]
        if done > b.n:
            b.update(done - b.n)
        if done >= total:
            b.close()

    return update
