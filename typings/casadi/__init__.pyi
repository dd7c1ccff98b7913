# CasADi's bundled stubs are narrower than its runtime (SX/MX/DM/NumPy interchange, buffer
# views); the project type-checks its own code and treats CasADi as untyped.
from typing import Any

def __getattr__(name: str) -> Any: ...
