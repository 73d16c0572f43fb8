from http import HTTPStatus
from typing import Any
from urllib.parse import quote

import httpx

from ... import errors
from ...client import AuthenticatedClient, Client
from ...models.error_message import ErrorMessage
from ...models.http_validation_error import HTTPValidationError
from ...models.individual_out import IndividualOut
from ...types import UNSET, Response, Unset


def _get_kwargs(
    job_id: str,
    number: int,
    *,
    limit: int | Unset = 200,
    offset: int | Unset = 0,
) -> dict[str, Any]:

    params: dict[str, Any] = {}

    params["limit"] = limit

    params["offset"] = offset

    params = {k: v for k, v in params.items() if v is not UNSET and v is not None}

    _kwargs: dict[str, Any] = {
        "method": "get",
        "url": "/v1/jobs/{job_id}/generations/{number}/individuals".format(
            job_id=quote(str(job_id), safe=""),
            number=quote(str(number), safe=""),
        ),
        "params": params,
    }

    return _kwargs


def _parse_response(
    *, client: AuthenticatedClient | Client, response: httpx.Response
) -> ErrorMessage | HTTPValidationError | list[IndividualOut] | None:
    if response.status_code == 200:
        response_200 = []
        _response_200 = response.json()
        for response_200_item_data in _response_200:
            response_200_item = IndividualOut.from_dict(response_200_item_data)

            response_200.append(response_200_item)

        return response_200

    if response.status_code == 401:
        response_401 = ErrorMessage.from_dict(response.json())

        return response_401

    if response.status_code == 404:
        response_404 = ErrorMessage.from_dict(response.json())

        return response_404

    if response.status_code == 422:
        response_422 = HTTPValidationError.from_dict(response.json())

        return response_422

    if client.raise_on_unexpected_status:
        raise errors.UnexpectedStatus(response.status_code, response.content)
    else:
        return None


def _build_response(
    *, client: AuthenticatedClient | Client, response: httpx.Response
) -> Response[ErrorMessage | HTTPValidationError | list[IndividualOut]]:
    return Response(
        status_code=HTTPStatus(response.status_code),
        content=response.content,
        headers=response.headers,
        parsed=_parse_response(client=client, response=response),
    )


def sync_detailed(
    job_id: str,
    number: int,
    *,
    client: AuthenticatedClient,
    limit: int | Unset = 200,
    offset: int | Unset = 0,
) -> Response[ErrorMessage | HTTPValidationError | list[IndividualOut]]:
    """List individuals

     Individuals of generation ``number`` by index (paged).

    Args:
        job_id (str):
        number (int):
        limit (int | Unset):  Default: 200.
        offset (int | Unset):  Default: 0.

    Raises:
        errors.UnexpectedStatus: If the server returns an undocumented status code and Client.raise_on_unexpected_status is True.
        httpx.TimeoutException: If the request takes longer than Client.timeout.

    Returns:
        Response[ErrorMessage | HTTPValidationError | list[IndividualOut]]
    """

    kwargs = _get_kwargs(
        job_id=job_id,
        number=number,
        limit=limit,
        offset=offset,
    )

    response = client.get_httpx_client().request(
        **kwargs,
    )

    return _build_response(client=client, response=response)


def sync(
    job_id: str,
    number: int,
    *,
    client: AuthenticatedClient,
    limit: int | Unset = 200,
    offset: int | Unset = 0,
) -> ErrorMessage | HTTPValidationError | list[IndividualOut] | None:
    """List individuals

     Individuals of generation ``number`` by index (paged).

    Args:
        job_id (str):
        number (int):
        limit (int | Unset):  Default: 200.
        offset (int | Unset):  Default: 0.

    Raises:
        errors.UnexpectedStatus: If the server returns an undocumented status code and Client.raise_on_unexpected_status is True.
        httpx.TimeoutException: If the request takes longer than Client.timeout.

    Returns:
        ErrorMessage | HTTPValidationError | list[IndividualOut]
    """

    return sync_detailed(
        job_id=job_id,
        number=number,
        client=client,
        limit=limit,
        offset=offset,
    ).parsed


async def asyncio_detailed(
    job_id: str,
    number: int,
    *,
    client: AuthenticatedClient,
    limit: int | Unset = 200,
    offset: int | Unset = 0,
) -> Response[ErrorMessage | HTTPValidationError | list[IndividualOut]]:
    """List individuals

     Individuals of generation ``number`` by index (paged).

    Args:
        job_id (str):
        number (int):
        limit (int | Unset):  Default: 200.
        offset (int | Unset):  Default: 0.

    Raises:
        errors.UnexpectedStatus: If the server returns an undocumented status code and Client.raise_on_unexpected_status is True.
        httpx.TimeoutException: If the request takes longer than Client.timeout.

    Returns:
        Response[ErrorMessage | HTTPValidationError | list[IndividualOut]]
    """

    kwargs = _get_kwargs(
        job_id=job_id,
        number=number,
        limit=limit,
        offset=offset,
    )

    response = await client.get_async_httpx_client().request(**kwargs)

    return _build_response(client=client, response=response)


async def asyncio(
    job_id: str,
    number: int,
    *,
    client: AuthenticatedClient,
    limit: int | Unset = 200,
    offset: int | Unset = 0,
) -> ErrorMessage | HTTPValidationError | list[IndividualOut] | None:
    """List individuals

     Individuals of generation ``number`` by index (paged).

    Args:
        job_id (str):
        number (int):
        limit (int | Unset):  Default: 200.
        offset (int | Unset):  Default: 0.

    Raises:
        errors.UnexpectedStatus: If the server returns an undocumented status code and Client.raise_on_unexpected_status is True.
        httpx.TimeoutException: If the request takes longer than Client.timeout.

    Returns:
        ErrorMessage | HTTPValidationError | list[IndividualOut]
    """

    return (
        await asyncio_detailed(
            job_id=job_id,
            number=number,
            client=client,
            limit=limit,
            offset=offset,
        )
    ).parsed
