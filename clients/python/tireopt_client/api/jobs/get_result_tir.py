from http import HTTPStatus
from typing import Any
from urllib.parse import quote

import httpx

from ... import errors
from ...client import AuthenticatedClient, Client
from ...models.error_message import ErrorMessage
from ...models.get_result_tir_axle import GetResultTirAxle
from ...models.http_validation_error import HTTPValidationError
from ...types import UNSET, Response, Unset


def _get_kwargs(
    job_id: str,
    *,
    axle: GetResultTirAxle | Unset = GetResultTirAxle.BOTH,
) -> dict[str, Any]:

    params: dict[str, Any] = {}

    json_axle: str | Unset = UNSET
    if not isinstance(axle, Unset):
        json_axle = axle.value

    params["axle"] = json_axle

    params = {k: v for k, v in params.items() if v is not UNSET and v is not None}

    _kwargs: dict[str, Any] = {
        "method": "get",
        "url": "/v1/jobs/{job_id}/result.tir".format(
            job_id=quote(str(job_id), safe=""),
        ),
        "params": params,
    }

    return _kwargs


def _parse_response(
    *, client: AuthenticatedClient | Client, response: httpx.Response
) -> ErrorMessage | HTTPValidationError | str | None:
    if response.status_code == 200:
        response_200 = response.text
        return response_200

    if response.status_code == 401:
        response_401 = ErrorMessage.from_dict(response.json())

        return response_401

    if response.status_code == 404:
        response_404 = ErrorMessage.from_dict(response.json())

        return response_404

    if response.status_code == 409:
        response_409 = ErrorMessage.from_dict(response.json())

        return response_409

    if response.status_code == 422:
        response_422 = HTTPValidationError.from_dict(response.json())

        return response_422

    if client.raise_on_unexpected_status:
        raise errors.UnexpectedStatus(response.status_code, response.content)
    else:
        return None


def _build_response(
    *, client: AuthenticatedClient | Client, response: httpx.Response
) -> Response[ErrorMessage | HTTPValidationError | str]:
    return Response(
        status_code=HTTPStatus(response.status_code),
        content=response.content,
        headers=response.headers,
        parsed=_parse_response(client=client, response=response),
    )


def sync_detailed(
    job_id: str,
    *,
    client: AuthenticatedClient,
    axle: GetResultTirAxle | Unset = GetResultTirAxle.BOTH,
) -> Response[ErrorMessage | HTTPValidationError | str]:
    """Get result tir

     The best tire as a ``.tir`` file built on the base tire's file.

    Args:
        job_id (str):
        axle (GetResultTirAxle | Unset): A per-axle design's 'front' or 'rear' tire ('both': the
            tire of all four wheels, or the front tire of a per-axle design) Default:
            GetResultTirAxle.BOTH.

    Raises:
        errors.UnexpectedStatus: If the server returns an undocumented status code and Client.raise_on_unexpected_status is True.
        httpx.TimeoutException: If the request takes longer than Client.timeout.

    Returns:
        Response[ErrorMessage | HTTPValidationError | str]
    """

    kwargs = _get_kwargs(
        job_id=job_id,
        axle=axle,
    )

    response = client.get_httpx_client().request(
        **kwargs,
    )

    return _build_response(client=client, response=response)


def sync(
    job_id: str,
    *,
    client: AuthenticatedClient,
    axle: GetResultTirAxle | Unset = GetResultTirAxle.BOTH,
) -> ErrorMessage | HTTPValidationError | str | None:
    """Get result tir

     The best tire as a ``.tir`` file built on the base tire's file.

    Args:
        job_id (str):
        axle (GetResultTirAxle | Unset): A per-axle design's 'front' or 'rear' tire ('both': the
            tire of all four wheels, or the front tire of a per-axle design) Default:
            GetResultTirAxle.BOTH.

    Raises:
        errors.UnexpectedStatus: If the server returns an undocumented status code and Client.raise_on_unexpected_status is True.
        httpx.TimeoutException: If the request takes longer than Client.timeout.

    Returns:
        ErrorMessage | HTTPValidationError | str
    """

    return sync_detailed(
        job_id=job_id,
        client=client,
        axle=axle,
    ).parsed


async def asyncio_detailed(
    job_id: str,
    *,
    client: AuthenticatedClient,
    axle: GetResultTirAxle | Unset = GetResultTirAxle.BOTH,
) -> Response[ErrorMessage | HTTPValidationError | str]:
    """Get result tir

     The best tire as a ``.tir`` file built on the base tire's file.

    Args:
        job_id (str):
        axle (GetResultTirAxle | Unset): A per-axle design's 'front' or 'rear' tire ('both': the
            tire of all four wheels, or the front tire of a per-axle design) Default:
            GetResultTirAxle.BOTH.

    Raises:
        errors.UnexpectedStatus: If the server returns an undocumented status code and Client.raise_on_unexpected_status is True.
        httpx.TimeoutException: If the request takes longer than Client.timeout.

    Returns:
        Response[ErrorMessage | HTTPValidationError | str]
    """

    kwargs = _get_kwargs(
        job_id=job_id,
        axle=axle,
    )

    response = await client.get_async_httpx_client().request(**kwargs)

    return _build_response(client=client, response=response)


async def asyncio(
    job_id: str,
    *,
    client: AuthenticatedClient,
    axle: GetResultTirAxle | Unset = GetResultTirAxle.BOTH,
) -> ErrorMessage | HTTPValidationError | str | None:
    """Get result tir

     The best tire as a ``.tir`` file built on the base tire's file.

    Args:
        job_id (str):
        axle (GetResultTirAxle | Unset): A per-axle design's 'front' or 'rear' tire ('both': the
            tire of all four wheels, or the front tire of a per-axle design) Default:
            GetResultTirAxle.BOTH.

    Raises:
        errors.UnexpectedStatus: If the server returns an undocumented status code and Client.raise_on_unexpected_status is True.
        httpx.TimeoutException: If the request takes longer than Client.timeout.

    Returns:
        ErrorMessage | HTTPValidationError | str
    """

    return (
        await asyncio_detailed(
            job_id=job_id,
            client=client,
            axle=axle,
        )
    ).parsed
