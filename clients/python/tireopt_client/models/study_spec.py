from __future__ import annotations

from collections.abc import Mapping
from typing import Any, TypeVar, cast

from attrs import define as _attrs_define

from ..models.study_spec_model import StudySpecModel
from ..types import UNSET, Unset

T = TypeVar("T", bound="StudySpec")


@_attrs_define
class StudySpec:
    """Settings of an analysis job (``kind`` ``sensitivity``, ``correlation`` or
    ``metamodel``).

    ``sensitivity``: Sobol first-order and total indices of every OMC with respect to the
    design variables within their bounds, from a Saltelli sample of ``n·(d + 2)`` designs
    (:func:`analysis.sensitivity.sobol_analysis`; ``n`` a power of 2) with bootstrap
    intervals. ``correlation``: Pearson and Spearman matrices of the OMC over ``n`` Sobol
    designs and a suggested minimal independent set (|r| > ``threshold`` pairs thinned).
    ``metamodel``: one ``model`` (MLP or Gaussian process) per OMC trained on ``n`` Sobol
    designs, its ``folds``-fold figures (the method's Table VIII) and the quality gate's
    verdict per OMC (:func:`analysis.metamodel.fit_metamodel`).

        Attributes:
            conf (float | Unset):  Default: 0.95.
            folds (int | Unset): metamodel: cross-validation folds Default: 5.
            model (StudySpecModel | Unset): metamodel: the regressor Default: StudySpecModel.MLP.
            n (int | Unset): Base sample size Default: 64.
            n_bootstrap (int | Unset):  Default: 200.
            omc (list[str] | None | Unset): OMC analysed (default: all)
            threshold (float | Unset):  Default: 0.9.
    """

    conf: float | Unset = 0.95
    folds: int | Unset = 5
    model: StudySpecModel | Unset = StudySpecModel.MLP
    n: int | Unset = 64
    n_bootstrap: int | Unset = 200
    omc: list[str] | None | Unset = UNSET
    threshold: float | Unset = 0.9

    def to_dict(self) -> dict[str, Any]:
        conf = self.conf

        folds = self.folds

        model: str | Unset = UNSET
        if not isinstance(self.model, Unset):
            model = self.model.value

        n = self.n

        n_bootstrap = self.n_bootstrap

        omc: list[str] | None | Unset
        if isinstance(self.omc, Unset):
            omc = UNSET
        elif isinstance(self.omc, list):
            omc = self.omc

        else:
            omc = self.omc

        threshold = self.threshold

        field_dict: dict[str, Any] = {}

        field_dict.update({})
        if conf is not UNSET:
            field_dict["conf"] = conf
        if folds is not UNSET:
            field_dict["folds"] = folds
        if model is not UNSET:
            field_dict["model"] = model
        if n is not UNSET:
            field_dict["n"] = n
        if n_bootstrap is not UNSET:
            field_dict["n_bootstrap"] = n_bootstrap
        if omc is not UNSET:
            field_dict["omc"] = omc
        if threshold is not UNSET:
            field_dict["threshold"] = threshold

        return field_dict

    @classmethod
    def from_dict(cls: type[T], src_dict: Mapping[str, Any]) -> T:
        d = dict(src_dict)
        conf = d.pop("conf", UNSET)

        folds = d.pop("folds", UNSET)

        _model = d.pop("model", UNSET)
        model: StudySpecModel | Unset
        if isinstance(_model, Unset):
            model = UNSET
        else:
            model = StudySpecModel(_model)

        n = d.pop("n", UNSET)

        n_bootstrap = d.pop("n_bootstrap", UNSET)

        def _parse_omc(data: object) -> list[str] | None | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            try:
                if not isinstance(data, list):
                    raise TypeError()
                omc_type_0 = cast(list[str], data)

                return omc_type_0
            except (TypeError, ValueError, AttributeError, KeyError):
                pass
            return cast(list[str] | None | Unset, data)

        omc = _parse_omc(d.pop("omc", UNSET))

        threshold = d.pop("threshold", UNSET)

        study_spec = cls(
            conf=conf,
            folds=folds,
            model=model,
            n=n,
            n_bootstrap=n_bootstrap,
            omc=omc,
            threshold=threshold,
        )

        return study_spec
