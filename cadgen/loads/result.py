"""placeholder"""
def analyze_loads(*a, **k):
    raise NotImplementedError
class LoadsResult: pass
