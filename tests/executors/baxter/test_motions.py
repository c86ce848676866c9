

def test_lexicon_action_names_find_their_patterns():
    from executors.baxter.motions import load_motions
    library = load_motions()
    assert library.get("Put_on_top") is library.get("Put") is library.get("PutOnTop")
    assert library.get("Take_down") is library.get("Take")
    assert library.get("put") is library.get("Put") and library.get("Frobnicate") is None
