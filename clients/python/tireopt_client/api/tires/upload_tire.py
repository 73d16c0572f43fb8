from http import HTTPStatus
from typing import Any

import httpx

from ... import errors
from ...client import AuthenticatedClient, Client
from ...models.error_message import ErrorMessage
from ...models.http_validation_error import HTTPValidationError
from ...models.tire_out import TireOut
from ...models.tire_upload import TireUpload
from ...types import Response


def _get_kwargs(
    *,
    body: TireUpload,
) -> dict[str, Any]:
    headers: dict[str, Any] = {}

    _kwargs: dict[str, Any] = {
        "method": "post",
        "url": "/v1/tires",
    }

    _kwargs["json"] = body.to_dict()

    headers["Content-Type"] = "application/json"

    _kwargs["headers"] = headers
    return _kwargs


def _parse_response(
    *, client: AuthenticatedClient | Client, response: httpx.Response
) -> ErrorMessage | HTTPValidationError | TireOut | None:
    if response.status_code == 201:
        response_201 = TireOut.from_dict(response.json())

        return response_201

    if response.status_code == 401:
        response_401 = ErrorMessage.from_dict(response.json())

        return response_401

    if response.status_code == 413:
        response_413 = ErrorMessage.from_dict(response.json())

        return response_413

    if response.status_code == 422:
        response_422 = HTTPValidationError.from_dict(response.json())

        return response_422

    if response.status_code == 429:
        response_429 = ErrorMessage.from_dict(response.json())

        return response_429

    if client.raise_on_unexpected_status:
        raise errors.UnexpectedStatus(response.status_code, response.content)
    else:
        return None


def _build_response(
    *, client: AuthenticatedClient | Client, response: httpx.Response
) -> Response[ErrorMessage | HTTPValidationError | TireOut]:
    return Response(
        status_code=HTTPStatus(response.status_code),
        content=response.content,
        headers=response.headers,
        parsed=_parse_response(client=client, response=response),
    )


def sync_detailed(
    *,
    client: AuthenticatedClient,
    body: TireUpload,
) -> Response[ErrorMessage | HTTPValidationError | TireOut]:
    """Upload tire

     Store a ``.tir`` file (parsed: a bad file is 422 naming the line; at most
    ``TIREOPT_MAX_TIRES_PER_USER`` tires per user, 429 beyond).

    Args:
        body (TireUpload):

    Raises:
        errors.UnexpectedStatus: If the server returns an undocumented status code and Client.raise_on_unexpected_status is True.
        httpx.TimeoutException: If the request takes longer than Client.timeout.

    Returns:
        Response[ErrorMessage | HTTPValidationError | TireOut]
    """

    kwargs = _get_kwargs(
        body=body,
    )

    response = client.get_httpx_client().request(
        **kwargs,
    )

    return _build_response(client=client, response=response)


def sync(
    *,
    client: AuthenticatedClient,
    body: TireUpload,
) -> ErrorMessage | HTTPValidationError | TireOut | None:
    """Upload tire

     Store a ``.tir`` file (parsed: a bad file is 422 naming the line; at most
    ``TIREOPT_MAX_TIRES_PER_USER`` tires per user, 429 beyond).

    Args:
        body (TireUpload):

    Raises:
        errors.UnexpectedStatus: If the server returns an undocumented status code and Client.raise_on_unexpected_status is True.
        httpx.TimeoutException: If the request takes longer than Client.timeout.

    Returns:
        ErrorMessage | HTTPValidationError | TireOut
    """

    return sync_detailed(
        client=client,
        body=body,
    ).parsed


async def asyncio_detailed(
    *,
    client: AuthenticatedClient,
    body: TireUpload,
) -> Response[ErrorMessage | HTTPValidationError | TireOut]:
    """Upload tire

     Store a ``.tir`` file (parsed: a bad file is 422 naming the line; at most
    ``TIREOPT_MAX_TIRES_PER_USER`` tires per user, 429 beyond).

    Args:
        body (TireUpload):

    Raises:
        errors.UnexpectedStatus: If the server returns an undocumented status code and Client.raise_on_unexpected_status is True.
        httpx.TimeoutException: If the request takes longer than Client.timeout.

    Returns:
        Response[ErrorMessage | HTTPValidationError | TireOut]
    """

    kwargs = _get_kwargs(
        body=body,
    )

    response = await client.get_async_httpx_client().request(**kwargs)

    return _build_response(client=client, response=response)


async def asyncio(
    *,
    client: AuthenticatedClient,
    body: TireUpload,
) -> ErrorMessage | HTTPValidationError | TireOut | None:
    """Upload tire

     Store a ``.tir`` file (parsed: a bad file is 422 naming the line; at most
    ``TIREOPT_MAX_TIRES_PER_USER`` tires per user, 429 beyond).

    Args:
        body (TireUpload):

    Raises:
        errors.UnexpectedStatus: If the server returns an undocumented status code and Client.raise_on_unexpected_status is True.
        httpx.TimeoutException: If the request takes longer than Client.timeout.

    Returns:
        ErrorMessage | HTTPValidationError | TireOut
    """

    return (
        await asyncio_detailed(
            client=client,
            body=body,
        )
    ).parsed
