"""scikit-learn style parameter handling for estimators and learning rules.

An object whose constructor only stores its keyword arguments, under the same
names, gets :meth:`~Params.get_params`, :meth:`~Params.set_params` and a
``repr`` from this mixin. Validation is left to ``fit`` (or the rule's
``learn``), as in scikit-learn.
"""

from __future__ import annotations

import inspect


class Params:
    """Mixin: ``get_params(deep)``, ``set_params(**params)`` and ``repr`` from the constructor's signature."""

    @classmethod
    def _param_names(cls):
        signature = inspect.signature(cls.__init__)
        return [p.name for p in signature.parameters.values()
                if p.name != "self" and p.kind in (p.POSITIONAL_OR_KEYWORD, p.KEYWORD_ONLY)]

    def get_params(self, deep=True):
        """Constructor parameters as a dict.

        Parameters
        ----------
        deep : bool, default True
            Also list the parameters of parameters that are themselves
            objects with ``get_params`` (e.g. a rule object), as
            ``"<name>__<parameter>"``.

        Returns
        -------
        dict
        """
        out = {}
        for name in self._param_names():
            value = getattr(self, name)
            out[name] = value
            if deep and hasattr(value, "get_params") and not isinstance(value, type):
                out.update((f"{name}__{k}", v) for k, v in value.get_params(deep=True).items())
        return out

    def set_params(self, **params):
        """Set constructor parameters; ``"<name>__<parameter>"`` reaches into a nested object.

        Returns
        -------
        self

        Raises
        ------
        ValueError
            For a name that is not a parameter, or a nested name whose
            parameter holds no object with ``set_params``.
        """
        known = self._param_names()
        nested = {}
        for key, value in params.items():
            name, sep, sub = key.partition("__")
            if name not in known:
                raise ValueError(
                    f"{type(self).__name__} has no parameter {name!r}; known: {', '.join(known)}")
            if sep:
                nested.setdefault(name, {})[sub] = value
            else:
                setattr(self, name, value)
        for name, sub_params in nested.items():
            target = getattr(self, name)
            if not hasattr(target, "set_params") or isinstance(target, type):
                raise ValueError(
                    f"{name}__{next(iter(sub_params))}: {name} is {target!r}, not an object with "
                    f"parameters; set {name} to one first")
            target.set_params(**sub_params)
        return self

    def __repr__(self):
        args = ", ".join(f"{k}={v!r}" for k, v in self.get_params(deep=False).items())
        return f"{type(self).__name__}({args})"
