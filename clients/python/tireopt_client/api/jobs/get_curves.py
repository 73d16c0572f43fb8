from http import HTTPStatus
from typing import Any
from urllib.parse import quote

import httpx

from ... import errors
from ...client import AuthenticatedClient, Client
from ...models.error_message import ErrorMessage
from ...models.http_validation_error import HTTPValidationError
from ...models.job_curves_out import JobCurvesOut
from ...types import Response


def _get_kwargs(
    job_id: str,
) -> dict[str, Any]:

    _kwargs: dict[str, Any] = {
        "method": "get",
        "url": "/v1/jobs/{job_id}/curves".format(
            job_id=quote(str(job_id), safe=""),
        ),
    }

    return _kwargs


def _parse_response(
    *, client: AuthenticatedClient | Client, response: httpx.Response
) -> ErrorMessage | HTTPValidationError | JobCurvesOut | None:
    if response.status_code == 200:
        response_200 = JobCurvesOut.from_dict(response.json())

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
) -> Response[ErrorMessage | HTTPValidationError | JobCurvesOut]:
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
) -> Response[ErrorMessage | HTTPValidationError | JobCurvesOut]:
    """Get curves

     Tire curves F_y(α), F_x(κ), M_z(α) (pure slip, γ = 0, ISO-W) and the ramp-steer β(a_y),
    δ_H(a_y) (ISO 8855) of the base tire, the target tire (if the job has one) and the best
    tire so far, on the job's vehicle. Computed once per best individual (a few tenths of a
    second) and kept in memory.

    Args:
        job_id (str):

    Raises:
        errors.UnexpectedStatus: If the server returns an undocumented status code and Client.raise_on_unexpected_status is True.
        httpx.TimeoutException: If the request takes longer than Client.timeout.

    Returns:
        Response[ErrorMessage | HTTPValidationError | JobCurvesOut]
    """

    kwargs = _get_kwargs(
        job_id=job_id,
    )

    response = client.get_httpx_client().request(
        **kwargs,
    )

    return _build_response(client=client, response=response)


def sync(
    job_id: str,
    *,
    client: AuthenticatedClient,
) -> ErrorMessage | HTTPValidationError | JobCurvesOut | None:
    """Get curves

     Tire curves F_y(α), F_x(κ), M_z(α) (pure slip, γ = 0, ISO-W) and the ramp-steer β(a_y),
    δ_H(a_y) (ISO 8855) of the base tire, the target tire (if the job has one) and the best
    tire so far, on the job's vehicle. Computed once per best individual (a few tenths of a
    second) and kept in memory.

    Args:
        job_id (str):

    Raises:
        errors.UnexpectedStatus: If the server returns an undocumented status code and Client.raise_on_unexpected_status is True.
        httpx.TimeoutException: If the request takes longer than Client.timeout.

    Returns:
        ErrorMessage | HTTPValidationError | JobCurvesOut
    """

    return sync_detailed(
        job_id=job_id,
        client=client,
    ).parsed


async def asyncio_detailed(
    job_id: str,
    *,
    client: AuthenticatedClient,
) -> Response[ErrorMessage | HTTPValidationError | JobCurvesOut]:
    """Get curves

     Tire curves F_y(α), F_x(κ), M_z(α) (pure slip, γ = 0, ISO-W) and the ramp-steer β(a_y),
    δ_H(a_y) (ISO 8855) of the base tire, the target tire (if the job has one) and the best
    tire so far, on the job's vehicle. Computed once per best individual (a few tenths of a
    second) and kept in memory.

    Args:
        job_id (str):

    Raises:
        errors.UnexpectedStatus: If the server returns an undocumented status code and Client.raise_on_unexpected_status is True.
        httpx.TimeoutException: If the request takes longer than Client.timeout.

    Returns:
        Response[ErrorMessage | HTTPValidationError | JobCurvesOut]
    """

    kwargs = _get_kwargs(
        job_id=job_id,
    )

    response = await client.get_async_httpx_client().request(**kwargs)

    return _build_response(client=client, response=response)


async def asyncio(
    job_id: str,
    *,
    client: AuthenticatedClient,
) -> ErrorMessage | HTTPValidationError | JobCurvesOut | None:
    """Get curves

     Tire curves F_y(α), F_x(κ), M_z(α) (pure slip, γ = 0, ISO-W) and the ramp-steer β(a_y),
    δ_H(a_y) (ISO 8855) of the base tire, the target tire (if the job has one) and the best
    tire so far, on the job's vehicle. Computed once per best individual (a few tenths of a
    second) and kept in memory.

    Args:
        job_id (str):

    Raises:
        errors.UnexpectedStatus: If the server returns an undocumented status code and Client.raise_on_unexpected_status is True.
        httpx.TimeoutException: If the request takes longer than Client.timeout.

    Returns:
        ErrorMessage | HTTPValidationError | JobCurvesOut
    """

    return (
        await asyncio_detailed(
            job_id=job_id,
            client=client,
        )
    ).parsed
