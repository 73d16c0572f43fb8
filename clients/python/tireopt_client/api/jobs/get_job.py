from http import HTTPStatus
from typing import Any, Literal, cast
from urllib.parse import quote

import httpx

from ... import errors
from ...client import AuthenticatedClient, Client
from ...models.error_message import ErrorMessage
from ...models.http_validation_error import HTTPValidationError
from ...models.job_out import JobOut
from ...types import UNSET, Response, Unset


def _get_kwargs(
    job_id: str,
    *,
    include: list[Literal["spec"]] | Unset = UNSET,
    if_none_match: None | str | Unset = UNSET,
) -> dict[str, Any]:
    headers: dict[str, Any] = {}
    if not isinstance(if_none_match, Unset):
        headers["if-none-match"] = if_none_match

    params: dict[str, Any] = {}

    json_include: list[Literal["spec"]] | Unset = UNSET
    if not isinstance(include, Unset):
        json_include = include

    params["include"] = json_include

    params = {k: v for k, v in params.items() if v is not UNSET and v is not None}

    _kwargs: dict[str, Any] = {
        "method": "get",
        "url": "/v1/jobs/{job_id}".format(
            job_id=quote(str(job_id), safe=""),
        ),
        "params": params,
    }

    _kwargs["headers"] = headers
    return _kwargs


def _parse_response(
    *, client: AuthenticatedClient | Client, response: httpx.Response
) -> Any | ErrorMessage | HTTPValidationError | JobOut | None:
    if response.status_code == 200:
        response_200 = JobOut.from_dict(response.json())

        return response_200

    if response.status_code == 304:
        response_304 = cast(Any, None)
        return response_304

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
) -> Response[Any | ErrorMessage | HTTPValidationError | JobOut]:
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
    include: list[Literal["spec"]] | Unset = UNSET,
    if_none_match: None | str | Unset = UNSET,
) -> Response[Any | ErrorMessage | HTTPValidationError | JobOut]:
    """Get job

     One job (without its spec unless ``?include=spec``); ``ETag: W/"<id>-<version>"`` and
    ``If-None-Match`` → 304.

    Args:
        job_id (str):
        include (list[Literal['spec']] | Unset): Parts to include: 'spec' (the submitted spec,
            with the tires' .tir texts; left out by default)
        if_none_match (None | str | Unset):

    Raises:
        errors.UnexpectedStatus: If the server returns an undocumented status code and Client.raise_on_unexpected_status is True.
        httpx.TimeoutException: If the request takes longer than Client.timeout.

    Returns:
        Response[Any | ErrorMessage | HTTPValidationError | JobOut]
    """

    kwargs = _get_kwargs(
        job_id=job_id,
        include=include,
        if_none_match=if_none_match,
    )

    response = client.get_httpx_client().request(
        **kwargs,
    )

    return _build_response(client=client, response=response)


def sync(
    job_id: str,
    *,
    client: AuthenticatedClient,
    include: list[Literal["spec"]] | Unset = UNSET,
    if_none_match: None | str | Unset = UNSET,
) -> Any | ErrorMessage | HTTPValidationError | JobOut | None:
    """Get job

     One job (without its spec unless ``?include=spec``); ``ETag: W/"<id>-<version>"`` and
    ``If-None-Match`` → 304.

    Args:
        job_id (str):
        include (list[Literal['spec']] | Unset): Parts to include: 'spec' (the submitted spec,
            with the tires' .tir texts; left out by default)
        if_none_match (None | str | Unset):

    Raises:
        errors.UnexpectedStatus: If the server returns an undocumented status code and Client.raise_on_unexpected_status is True.
        httpx.TimeoutException: If the request takes longer than Client.timeout.

    Returns:
        Any | ErrorMessage | HTTPValidationError | JobOut
    """

    return sync_detailed(
        job_id=job_id,
        client=client,
        include=include,
        if_none_match=if_none_match,
    ).parsed


async def asyncio_detailed(
    job_id: str,
    *,
    client: AuthenticatedClient,
    include: list[Literal["spec"]] | Unset = UNSET,
    if_none_match: None | str | Unset = UNSET,
) -> Response[Any | ErrorMessage | HTTPValidationError | JobOut]:
    """Get job

     One job (without its spec unless ``?include=spec``); ``ETag: W/"<id>-<version>"`` and
    ``If-None-Match`` → 304.

    Args:
        job_id (str):
        include (list[Literal['spec']] | Unset): Parts to include: 'spec' (the submitted spec,
            with the tires' .tir texts; left out by default)
        if_none_match (None | str | Unset):

    Raises:
        errors.UnexpectedStatus: If the server returns an undocumented status code and Client.raise_on_unexpected_status is True.
        httpx.TimeoutException: If the request takes longer than Client.timeout.

    Returns:
        Response[Any | ErrorMessage | HTTPValidationError | JobOut]
    """

    kwargs = _get_kwargs(
        job_id=job_id,
        include=include,
        if_none_match=if_none_match,
    )

    response = await client.get_async_httpx_client().request(**kwargs)

    return _build_response(client=client, response=response)


async def asyncio(
    job_id: str,
    *,
    client: AuthenticatedClient,
    include: list[Literal["spec"]] | Unset = UNSET,
    if_none_match: None | str | Unset = UNSET,
) -> Any | ErrorMessage | HTTPValidationError | JobOut | None:
    """Get job

     One job (without its spec unless ``?include=spec``); ``ETag: W/"<id>-<version>"`` and
    ``If-None-Match`` → 304.

    Args:
        job_id (str):
        include (list[Literal['spec']] | Unset): Parts to include: 'spec' (the submitted spec,
            with the tires' .tir texts; left out by default)
        if_none_match (None | str | Unset):

    Raises:
        errors.UnexpectedStatus: If the server returns an undocumented status code and Client.raise_on_unexpected_status is True.
        httpx.TimeoutException: If the request takes longer than Client.timeout.

    Returns:
        Any | ErrorMessage | HTTPValidationError | JobOut
    """

    return (
        await asyncio_detailed(
            job_id=job_id,
            client=client,
            include=include,
            if_none_match=if_none_match,
        )
    ).parsed
